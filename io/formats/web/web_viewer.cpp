#include "io/formats/web/web_viewer.hpp"

#include <fstream>
#include <system_error>

#include <unistd.h>

#include "io/guards/atomic_file.hpp"

namespace relrad {

namespace {

#include "web_assets.inc"

constexpr const char* marker_name = "relrad-viewer.txt";

void write_bytes(const std::filesystem::path& file, const void* data, size_t size) {
  std::ofstream out(file, std::ios::binary);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) throw OutputError(file.string() + ": cannot write (disk full or no permission?)");
}

/// Whether an existing dir may be replaced: empty, or an earlier export.
bool replaceable(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return false;
  return std::filesystem::is_empty(dir, ec) || std::filesystem::exists(dir / marker_name, ec);
}

/// dir without a trailing separator ("out/viewer/" names the folder "out/viewer").
std::filesystem::path folder_name(const std::filesystem::path& dir) {
  return dir.has_filename() ? dir : dir.parent_path();
}

}  // namespace

std::span<const WebAsset> web_assets() { return assets; }

std::string base64_encode(std::span<const std::uint8_t> bytes) {
  static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    std::uint32_t v = static_cast<std::uint32_t>(bytes[i]) << 16;
    if (n > 1) v |= static_cast<std::uint32_t>(bytes[i + 1]) << 8;
    if (n > 2) v |= bytes[i + 2];
    for (size_t k = 0; k < 4; ++k) out.push_back(k <= n ? table[(v >> (18 - 6 * k)) & 63] : '=');
  }
  return out;
}

std::string web_scene_script(std::span<const std::uint8_t> container) {
  return "// relrad web scene (io/formats/web/web_scene.hpp), base64.\nrelradScene(\"" +
         base64_encode(container) + "\");\n";
}

void check_web_viewer_target(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target = folder_name(dir);
  if (fs::exists(target, ec) && !replaceable(target))
    throw OutputError(target.string() +
                      ": exists and is not an empty folder or an earlier relrad export; "
                      "choose a new folder name");
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(parent, ec))
    throw OutputError(target.string() + ": folder " + parent.string() + " does not exist");
}

void write_web_viewer(const std::filesystem::path& dir, std::span<const std::uint8_t> container) {
  namespace fs = std::filesystem;
  std::error_code ec;
  check_web_viewer_target(dir);
  const fs::path target = folder_name(dir);
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const fs::path temporary = temporary_path_for(target);
  try {
    if (!fs::create_directory(temporary, ec) || ec)
      throw OutputError(target.string() + ": cannot create a folder in " + parent.string() + ": " +
                        ec.message());
    for (const WebAsset& a : web_assets()) write_bytes(temporary / a.name, a.bytes.data(), a.bytes.size());
    const std::string script = web_scene_script(container);
    write_bytes(temporary / "scene.js", script.data(), script.size());
    const std::string marker =
        "Written by relrad export: this folder is replaced whole by the next export to it.\n";
    write_bytes(temporary / marker_name, marker.data(), marker.size());
    if (fs::exists(target, ec)) {
      // Move the earlier export aside first: rename cannot replace a non-empty folder.
      const fs::path old = temporary_path_for(target);
      fs::rename(target, old);
      fs::rename(temporary, target);
      fs::remove_all(old, ec);
    } else {
      fs::rename(temporary, target);
    }
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(temporary, ec);
    throw OutputError(target.string() + ": " + e.what());
  } catch (...) {
    fs::remove_all(temporary, ec);
    throw;
  }
}

}  // namespace relrad
