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

/// Links a solve is expected to make before any is built: 250 sqrt(0.005 / refine_epsilon) per
/// patch (250 at the default 0.005). Measured: the classroom 227 at 0.005 and 126 at 0.02 (a
/// fourfold threshold halves them, not quarters), the Cornell box 150-160 at 0.005, 100 at 0.01
/// and 68 at 0.04 with subdivision rounds. An up-front figure, for refusing a run that cannot
/// fit before meshing and refining; the refinement then checks the links it actually holds
/// (link_memory).
double expected_links(double patches, double refine_epsilon);

/// Bytes per link while the links are built and iterated: the link arrays (source, form
/// factor, direction, visible fraction, class shares, the radiosity a cluster source's rays
/// saw), the half-links and their index while the arrays are sorted, the node pairs and the
/// pair cache of the pass before (fitted with the other constants below to the peaks
/// tests/bench/bench_memory measures; the radiosity weighting added 6-8 of the 81).
inline constexpr double bytes_per_link = 81.0;

/// A radiosity solve with `links` links and its solution file, as the larger of its two phases
/// (what one holds is freed before the other peaks): the solve (links, bytes_per_link each;
/// the solver's rows, 4 floats per patch and bin (the corner irradiances, 3 per patch and lit
/// bin, come after the iterations and the matrices they replace are freed first: no peak of
/// bench_memory rose by 1% with them); 24 MB for the shadow-ray batches and the
/// freed scratch that keep_freed_heap_memory keeps, 5-7 MB of it) and the writing (the
/// solution's and the VTK arrays: 11 floats per patch and bin, 2 per vertex and bin). Within
/// 3-22% above the peaks bench_memory measures (Cornell box at 1k-10k patches and
/// 64-4096 bins, the classroom at two link thresholds), the process's baseline and the
/// meshing's memory (meshing_memory) counted apart.
std::vector<MemoryItem> solve_memory(double patches, double vertices, double bins, double links);

/// `links` links being refined (bytes_per_link each), the setting to change named.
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
