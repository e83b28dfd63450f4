// Benchmark (prints figures, not a test): Cornell-like box at ~1k, ~10k, ~100k patches, 64 bins.
// Usage: bench_solve [max_patches=100000] [threads=0]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "mesh/ray_engine.hpp"
#include "../radiosity/solver_scenes.hpp"

using namespace relrad;

namespace {

// Raw Embree throughput on segments of the same kind as the solver's: between random points of
// random patch pairs, batched like the solver (one batch per receiver, 256 rays), rays/s.
double raw_occlusion_rate(const PatchMesh& mesh, int threads) {
  const RayEngine engine(mesh);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> face(0, mesh.face_count() - 1);
  const int batch = 256, batches = 4000;
  std::vector<std::vector<Ray>> rays(batches, std::vector<Ray>(batch));
  for (auto& b : rays)
    for (Ray& r : b) {
      const int i = face(rng), j = face(rng);
      r.origin = mesh.centroid(i).cast<float>();
      r.direction = (mesh.centroid(j) - mesh.centroid(i)).cast<float>();
      r.t_near = 1e-4f;
      r.t_far = 1.0f - 1e-4f;
      r.ignore0 = i;
      r.ignore1 = j;
    }
  tbb::global_control control(tbb::global_control::max_allowed_parallelism,
                              threads > 0 ? threads : 2);
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(0, batches, [&](int b) {
    std::vector<unsigned char> hit(batch);
    engine.occluded(rays[b], hit);
  });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(batch) * batches / s;
}

}  // namespace

int main(int argc, char** argv) {
  const int max_patches = argc > 1 ? std::atoi(argv[1]) : 100000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 0;
  std::printf("%8s %10s %12s %10s %10s %8s %8s %8s %8s %6s\n", "patches", "links", "rays",
              "vis Mr/s", "raw Mr/s", "ff s", "solve s", "total s", "peak MB", "iters");
  for (int target : {1000, 10000, 100000}) {
    if (target > max_patches) break;
    // The box's total area is about 6.9 m^2 (walls + block); edge for ~target patches.
    const double edge = edge_for_patch_count(6.9, target);
    const Scene scene = test::cornell_scene(edge, 64);
    SolverOptions opt;
    opt.threads = threads;
    const Solution s = solve_radiosity(scene, opt);
    const SolverReport& r = s.report;
    const double raw = raw_occlusion_rate(s.scene.mesh, threads);
    std::printf("%8d %10lld %12lld %10.2f %10.2f %8.2f %8.2f %8.2f %8.0f %6d\n",
                s.scene.mesh.face_count(), r.links, r.rays,
                r.rays / r.form_factor_seconds / 1e6, raw / 1e6, r.form_factor_seconds,
                r.solve_seconds, r.total_seconds, r.peak_memory_mb, r.iterations);
    std::fflush(stdout);
  }
  std::printf("vis Mr/s = visibility rays / whole form-factor phase time (includes the contour\n"
              "quadrature and refinement, so it is a lower bound of the ray rate itself).\n");
}
