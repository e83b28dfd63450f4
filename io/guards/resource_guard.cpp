#include "io/guards/resource_guard.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <sys/resource.h>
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

/// The process's own pages, bytes: resident (VmRSS) or virtual (VmSize) from /proc/self/status.
double process_bytes(const char* key) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) return std::atof(line.c_str() + std::strlen(key)) * 1024.0;
  return 0.0;
}

/// RELRAD_MEMORY_LIMIT_MB caps this process's resident memory (MB = 2^20 bytes): what is left of
/// it after the process's baseline (libraries, the scene read so far). Empty and unset: no cap;
/// anything else not a positive number is an error (it would otherwise turn the guard off).
std::optional<double> environment_limit() {
  const char* text = std::getenv("RELRAD_MEMORY_LIMIT_MB");
  if (!text) return std::nullopt;
  char* end = nullptr;
  const double mb = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(mb) || !(mb > 0.0))
    throw ResourceError("RELRAD_MEMORY_LIMIT_MB=" + std::string(text).substr(0, 40) +
                        ": must be a number of MB > 0 (unset it for no cap)");
  return std::max(0.0, mb * 1024.0 * 1024.0 - process_bytes("VmRSS:"));
}

/// RLIMIT_AS (`ulimit -v`) caps the address space: what is left of it after the process's own.
std::optional<double> address_space_limit() {
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return std::nullopt;
  return std::max(0.0, static_cast<double>(limit.rlim_cur) - process_bytes("VmSize:"));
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
  for (const auto& candidate : {meminfo_available(), cgroup_available(), environment_limit(),
                                address_space_limit()})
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

double expected_links(double patches, double refine_epsilon) {
  return patches * 250.0 * std::sqrt(0.005 / std::max(refine_epsilon, 1e-6));
}

std::vector<MemoryItem> solve_memory(double patches, double vertices, double bins, double links) {
  const std::string grid = "meshing.patch_count or wavelengths.bins";
  const double per_patch = patches > 0 ? links / patches : 0.0;
  std::vector<MemoryItem> solving{
      {"form-factor links (about " + std::to_string(std::llround(per_patch)) + " per patch, " +
           std::to_string(std::llround(bytes_per_link)) + " bytes each)",
       links * bytes_per_link, "meshing.patch_count"},
      {"solver rows (patches x bins x 4 floats)", patches * bins * 16.0, grid},
      {"shadow-ray batches and the freed scratch the heap keeps for reuse", 24.0 * 1024 * 1024, ""},
  };
  std::vector<MemoryItem> writing{
      {"solution arrays (patches x bins x 11 floats)", patches * bins * 44.0, grid},
      {"vertex reconstruction (vertices x bins x 2 floats)", vertices * bins * 8.0, grid},
  };
  auto sum = [](const std::vector<MemoryItem>& items) {
    double total = 0.0;
    for (const MemoryItem& item : items) total += item.bytes;
    return total;
  };
  return sum(solving) >= sum(writing) ? solving : writing;
}

MemoryItem link_memory(double links) {
  return {"form-factor links (" + std::to_string(std::llround(bytes_per_link)) + " bytes each)",
          links * bytes_per_link,
          "meshing.patch_count or --refine-rounds, or raise --link-threshold,"};
}

std::vector<MemoryItem> meshing_memory(double patches) {
  return {{"meshing (CGAL remeshing, patch mesh, ray-tracing BVH: about " +
               format_bytes(bytes_per_meshed_patch) + " per patch)",
           patches * bytes_per_meshed_patch, "meshing.patch_count"}};
}

std::vector<MemoryItem> image_memory(double width, double height, double spectral_channels,
                                     bool writer_libraries) {
  const double pixels = width * height;
  std::vector<MemoryItem> items{
      {"rendered image (pixels x " + std::to_string(4 + static_cast<int>(spectral_channels)) +
           " floats)",
       pixels * (4.0 + spectral_channels) * 4.0, "--size or --wavelengths"},
      {"image file buffer (pixels x " + std::to_string(7 + static_cast<int>(spectral_channels)) +
           " floats)",
       pixels * (7.0 + spectral_channels) * 4.0, "--size or --wavelengths"},
  };
  if (writer_libraries)
    items.push_back({"image writer libraries (OpenImageIO and its codecs, loaded on first write)",
                     130.0 * 1024 * 1024, "nothing: free memory elsewhere"});
  return items;
}

}  // namespace relrad
