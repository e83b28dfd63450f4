// Reading a scene description (JSON, see io/formats/scene/scene_format.md) into a relrad::Scene.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "io/diagnostics.hpp"
#include "radiosity/scene.hpp"

namespace relrad {

/// The scene format version this reader understands ("format_version" in the file).
inline constexpr int scene_format_version = 1;

/// Largest accepted number of wavelength bins; more is almost surely a typo and would only cost
/// memory (the solver stores one radiosity per patch and bin).
inline constexpr int max_bin_count = 4096;

/// Largest accepted number of patches ("meshing.patch_count", and the estimate for a
/// "patch_size"): more would exhaust memory in meshing and in the solve.
inline constexpr int max_patch_count = 10000000;

/// Bounds on the work a scene may ask for. The defaults are relrad's; the fuzz target lowers
/// them so that every input is meshed in bounded time (a sanitizer build meshes 10,000 patches
/// in tens of seconds). A scene over a bound gets an error naming the setting.
struct SceneLimits {
  int max_patch_count = relrad::max_patch_count;
  /// Patch count when the scene sets neither meshing.patch_count nor meshing.patch_size.
  int default_patch_count = 10000;
  /// Called once the scene is checked and before any surface is meshed, with the number of
  /// patches meshing will make (patch_count, or the shapes' areas over their patch sizes; input
  /// triangles kept as they are count as read) and the wavelength bins: the memory guard
  /// refuses a scene too big here, before minutes of meshing (it throws ResourceError).
  std::function<void(double patches, int bins)> before_meshing;
};

/// Load the scene file: parse, check everything, read the mesh and spectrum files it names
/// (paths relative to its folder) and mesh all surfaces. Every problem found is added to
/// diagnostics; if any is an error, throws InputError carrying all of them. Warnings are kept in
/// diagnostics and copied to Scene::warnings.
Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics);

/// load_scene with limits (and their before_meshing hook), reporting the meshing's progress
/// when meshing_progress is given (see the overload below).
Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics,
                 const SceneLimits& limits,
                 const std::function<void(double)>& meshing_progress = {});

/// load_scene with the file's "meshing" replaced by meshing (patch_count and sharp_angle_deg;
/// patch_count 0 keeps the input triangles): for sweeps over patch counts without editing the
/// file (tests/bench/bench_accuracy.cpp). The file's own "meshing" is still checked, and shapes
/// with their own "patch_size" keep it.
Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics,
                 const MeshingOptions& meshing);

/// load_scene reporting the meshing's progress (fraction in [0, 1], from any thread; see
/// MeshingOptions::progress): for the commands' progress bar.
Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics,
                 const std::function<void(double)>& meshing_progress);

/// The same for scene text already in memory; display_name names it in messages and base_dir
/// resolves the files it names.
Scene load_scene_text(std::string_view text, const std::string& display_name,
                      const std::filesystem::path& base_dir, Diagnostics& diagnostics,
                      const SceneLimits& limits = {});

/// FNV-1a 64-bit hash of bytes as 16 lower-case hex digits: identifies a scene file version in
/// output metadata. Not cryptographic.
std::string fnv1a_hex(std::string_view bytes);

}  // namespace relrad
