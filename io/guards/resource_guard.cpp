#include "io/guards/resource_guard.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace relrad {

namespace {

/// The first number of a one-line file ("max" and missing files give nullopt).
std::optional<double> read_number(const char* file) {
  std::ifstream in(file);
  double value = 0.0;
  if (in >> value) return value;
  return std::nullopt;
}

std::optional<double> meminfo_available() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string key;
    double kb = 0.0;
    if (fields >> key >> kb && key == "MemAvailable:") return kb * 1024.0;
  }
  return std::nullopt;
}

std::optional<double> cgroup_available() {
  // cgroup v2, then v1; a limit far above any machine means "no limit".
  for (const auto& [limit_file, usage_file] :
       {std::pair{"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"},
        std::pair{"/sys/fs/cgroup/memory/memory.limit_in_bytes",
                  "/sys/fs/cgroup/memory/memory.usage_in_bytes"}}) {
    const auto limit = read_number(limit_file);
    if (!limit || *limit > 1e18) continue;
    return std::max(0.0, *limit - read_number(usage_file).value_or(0.0));
  }
  return std::nullopt;
}

std::optional<double> environment_limit() {
  const char* text = std::getenv("RELRAD_MEMORY_LIMIT_MB");
  if (!text || !*text) return std::nullopt;
  char* end = nullptr;
  const double mb = std::strtod(text, &end);
  if (end == text || !(mb > 0.0)) return std::nullopt;
  return mb * 1024.0 * 1024.0;
}

}  // namespace

std::string format_bytes(double bytes) {
  const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 5) {
    bytes /= 1000.0;
    ++u;
  }
  char text[64];
  std::snprintf(text, sizeof text, u == 0 ? "%.0f %s" : "%.3g %s", bytes, units[u]);
  return text;
}

std::optional<double> available_memory_bytes() {
  std::optional<double> least;
  for (const auto& candidate : {meminfo_available(), cgroup_available(), environment_limit()})
    if (candidate && (!least || *candidate < *least)) least = candidate;
  return least;
}

void check_memory(const std::string& task, const std::vector<MemoryItem>& items) {
  const auto available = available_memory_bytes();
  if (!available) return;
  double total = 0.0;
  for (const MemoryItem& item : items) total += item.bytes;
  // 10% headroom for what is not estimated (meshes, BVH, libraries, allocator slack).
  if (total <= 0.9 * *available) return;
  std::string parts, settings;
  for (const MemoryItem& item : items) {
    parts += "\n  " + item.what + ": " + format_bytes(item.bytes);
    if (!item.setting.empty() && settings.find(item.setting) == std::string::npos)
      settings += (settings.empty() ? "" : " or ") + item.setting;
  }
  throw ResourceError(task + " would need about " + format_bytes(total) + " of memory, but only " +
                      format_bytes(*available) + " is available;" +
                      (settings.empty() ? "" : " lower " + settings) + parts);
}

std::vector<MemoryItem> solve_memory(double patches, double vertices, double bins,
                                     double refine_epsilon) {
  const double per_bin = 4.0;  // float radiosity, W m^-2 nm^-1
  const double links_per_patch = 1.0 / std::max(refine_epsilon, 1e-6);
  return {
      {"radiosity arrays (patches x bins x 5 floats)",
       patches * bins * per_bin * 5.0, "meshing.patch_count or wavelengths.bins"},
      {"vertex reconstruction (vertices x bins x 1 float)", vertices * bins * per_bin,
       "meshing.patch_count or wavelengths.bins"},
      {"form-factor links (about " + std::to_string(static_cast<long long>(links_per_patch)) +
           " per patch, 40 bytes each)",
       patches * links_per_patch * 40.0, "meshing.patch_count"},
  };
}

std::vector<MemoryItem> image_memory(double width, double height, double spectral_channels) {
  const double pixels = width * height;
  return {
      {"rendered image (pixels x " + std::to_string(4 + static_cast<int>(spectral_channels)) +
           " floats)",
       pixels * (4.0 + spectral_channels) * 4.0, "--size or --wavelengths"},
      {"image file buffer (pixels x " + std::to_string(7 + static_cast<int>(spectral_channels)) +
           " floats)",
       pixels * (7.0 + spectral_channels) * 4.0, "--size or --wavelengths"},
  };
}

}  // namespace relrad
