// Memory estimates made before large allocations, so that a run too big for the machine is
// refused with the setting to change instead of being killed by the kernel hours later.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace relrad {

/// A run would need more memory than this process may use. The CLI prints it, exit code 1.
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One large structure: what it is, its estimated size (bytes) and the setting that scales it
/// ("meshing.patch_count", "wavelengths.bins", "--size", ...).
struct MemoryItem {
  std::string what;
  double bytes = 0.0;
  std::string setting;
};

/// Bytes this process may still allocate: the least of MemAvailable (/proc/meminfo), the cgroup
/// (v2 or v1) limit minus its usage, RLIMIT_AS (`ulimit -v`) minus the process's address space
/// (VmSize), and RELRAD_MEMORY_LIMIT_MB (environment, MB = 2^20 bytes: a farm job's cap, also
/// used by the tests) minus the process's resident memory (VmRSS: libraries ~145 MB, the scene
/// or solution read so far). nullopt when none is known. RELRAD_MEMORY_LIMIT_MB set to anything
/// but a positive number (0, "abc") throws ResourceError: it must not turn the guard off.
std::optional<double> available_memory_bytes();

/// Throws ResourceError when the items together exceed the available memory (with 10% kept for
/// everything not estimated). The message names the task, every item with its size, what is
/// available and the settings to lower. Does nothing when the available memory is unknown.
void check_memory(const std::string& task, const std::vector<MemoryItem>& items);

/// The arrays of a radiosity solve and its solution file: per patch and bin 11 floats (the
/// solver's rows, the solution's copies, cluster nodes, VTK arrays; measured by
/// tests/bench/bench_memory), per vertex and bin 2 floats, and the links (about
/// 1.25 / refine_epsilon per patch, as measured in the Cornell box; 40 bytes each).
std::vector<MemoryItem> solve_memory(double patches, double vertices, double bins,
                                     double refine_epsilon);

/// Links being refined: links x 40 bytes (as solve_memory counts them), the setting to change
/// named.
MemoryItem link_memory(double links);

/// Bytes per patch that meshing needs at its peak (CGAL's remeshing, the patch mesh and its
/// Embree BVH), measured by tests/bench/bench_memory with `relrad check`.
inline constexpr double bytes_per_meshed_patch = 2000.0;

/// Meshing a scene into `patches` patches (bytes_per_meshed_patch each).
std::vector<MemoryItem> meshing_memory(double patches);

/// A rendered image of width x height pixels (floats: XYZ, total, one per spectral channel),
/// and its file buffer (R, G, B, X, Y, Z, L and the spectral channels).
/// writer_libraries: also the image writer's libraries (librelrad_image.so with OpenImageIO and
/// the codecs it pulls in), which a command loads when it first writes an image: 120-154 MB
/// resident measured (bench_memory: a view's peak less a solve's baseline and the buffers).
std::vector<MemoryItem> image_memory(double width, double height, double spectral_channels,
                                     bool writer_libraries = true);

/// "1.5 GB", "320 MB", "12 kB".
std::string format_bytes(double bytes);

}  // namespace relrad
