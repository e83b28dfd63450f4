// Benchmark (prints figures, not a test): one 1920x1080 frame, 1 spp, full mode, of the
// Cornell-like box at ~10k patches and 64 bins, against casting the same frame's primary rays
// alone (cast_camera_rays: same tiles, packets, camera sampling and threading), same run.
// Usage: bench_view [SOLUTION.vtp | - (solve) | hand (radiosity filled in)] [threads=2] [frames=5]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "../radiosity/solver_scenes.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "view/renderer.hpp"

using namespace relrad;

namespace {

/// Median wall time of `frames` runs of work, in ms (after one warm-up run); cpu_ms receives
/// the median process CPU time (all threads), which a loaded shared machine distorts less.
double median_ms(int frames, const std::function<void()>& work, double* cpu_ms = nullptr) {
  work();
  std::vector<double> ms, cpu;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    work();
    cpu.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  if (cpu_ms) *cpu_ms = cpu[cpu.size() / 2];
  return ms[ms.size() / 2];
}

/// The box solved by solve_radiosity, or (hand = true, or if the solver fails) with a smooth
/// positive radiosity filled in by hand: rendering costs the same either way.
Solution cornell_solution(bool hand) {
  // The box's total area is about 6.9 m^2 (walls + block): edge for ~10k patches.
  Scene scene = test::cornell_scene(edge_for_patch_count(6.9, 10000), 64);
  scene.grid = WavelengthGrid::for_max_beta(0.9, 64);
  if (!hand) {
    try {
      return solve_radiosity(scene, SolverOptions{});
    } catch (const std::exception& e) {
      std::printf("solve_radiosity failed (%s): radiosity filled in by hand\n", e.what());
    }
  }
  Solution s;
  s.scene = std::move(scene);
  const PatchMesh& mesh = s.scene.mesh;
  const int bins = s.scene.grid.bins();
  s.reflected = Eigen::MatrixXf::Zero(mesh.face_count(), bins);
  s.emitted = Eigen::MatrixXf::Zero(mesh.face_count(), bins);
  s.vertex_reflected.resize(mesh.vertex_count(), bins);
  for (int v = 0; v < mesh.vertex_count(); ++v)
    for (int i = 0; i < bins; ++i)
      s.vertex_reflected(v, i) = static_cast<float>(1.0 + 0.5 * std::sin(3.0 * mesh.point(v).x() + 0.1 * i));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : "";
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const int frames = argc > 3 ? std::atoi(argv[3]) : 5;
  const Solution solution = file.empty() || file == "-" || file == "hand"
                                ? cornell_solution(file == "hand")
                                : read_solution(file);
  const tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
  const SceneView view(solution);

  // Inside the box near its open side, looking in, moving in at 0.5c: every ray hits a wall.
  CameraSpec spec;
  spec.position_m = Eigen::Vector3d(0.5, 0.5, 0.05);
  spec.forward = Eigen::Vector3d::UnitZ();
  spec.beta = Eigen::Vector3d(0.0, 0.0, 0.5);
  spec.vertical_fov_deg = 60.0;
  spec.width = 1920;
  spec.height = 1080;
  const Camera camera(spec);
  ShadingOptions options;
  options.mode = ViewMode::Full;

  // Camera sampling alone (jitter, aberration, D), on one thread: part of both figures below.
  double checksum = 0.0;
  const double sampling = median_ms(1, [&] {
    for (int y = 0; y < spec.height; ++y)
      for (int x = 0; x < spec.width; ++x) checksum += camera.sample(x, y, 0).doppler;
  });
  long long hits = 0;
  double cast_cpu = 0.0, frame_cpu = 0.0;
  const double cast = median_ms(frames, [&] { hits = cast_camera_rays(view, camera); }, &cast_cpu);
  const double frame = median_ms(frames, [&] { render(view, camera, options); }, &frame_cpu);
  const double pixels = static_cast<double>(spec.width) * spec.height;
  std::printf("patches %d, bins %d, %dx%d, 1 spp, %d threads, %lld of %.0f rays hit\n",
              view.mesh().face_count(), view.bins(), spec.width, spec.height, threads, hits, pixels);
  std::printf("camera sampling:   %8.1f ms on 1 thread (checksum %.6g)\n", sampling, checksum);
  std::printf("primary rays only: %8.1f ms wall, %8.1f ms CPU (%.1f M rays/s wall)\n", cast,
              cast_cpu, pixels / cast / 1e3);
  std::printf("full render:       %8.1f ms wall, %8.1f ms CPU per frame (%.1f M pixels/s wall)\n",
              frame, frame_cpu, pixels / frame / 1e3);
  std::printf("ratio render / rays: %.2f wall, %.2f CPU (targets: <= 1000 ms per frame on %d\n"
              "cores, i.e. <= %d ms CPU when the cores are not shared; ratio <= 2)\n",
              frame / cast, frame_cpu / cast_cpu, threads, 1000 * threads);
}
