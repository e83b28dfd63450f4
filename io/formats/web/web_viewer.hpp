// `relrad export SOLUTION -o DIR/`: the static browser viewer (view/web/) with the scene file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace relrad {

/// One file of the viewer, compiled in from view/web/ (CMake: generated/web_assets.inc).
struct WebAsset {
  std::string_view name;
  std::span<const unsigned char> bytes;
};
std::span<const WebAsset> web_assets();

/// Standard base64 (RFC 4648, with padding).
std::string base64_encode(std::span<const std::uint8_t> bytes);

/// The scene file of the viewer: the container (io/formats/web/web_scene.hpp) as base64 inside
/// one JavaScript call, relradScene("..."), because browsers refuse fetch() and XHR on file://
/// pages but do run <script src> files beside them.
std::string web_scene_script(std::span<const std::uint8_t> container);

/// Write the viewer into dir: the assets and scene.js. The folder appears whole or not at all:
/// everything is written into a temporary folder beside dir, then renamed to dir. An existing
/// dir is replaced only if it is empty or holds an earlier export (its relrad-viewer.txt
/// marker), so no other folder is ever deleted; otherwise OutputError.
void write_web_viewer(const std::filesystem::path& dir, std::span<const std::uint8_t> container);

/// Throws OutputError now, before long work, if write_web_viewer could not write dir: its parent
/// folder is missing, or dir exists and may not be replaced.
void check_web_viewer_target(const std::filesystem::path& dir);

}  // namespace relrad
