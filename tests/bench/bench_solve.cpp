// Benchmark (prints figures, not a test): the Cornell box example (examples/cornell_box,
// measured spectra, 64 bins) at several patch counts.
//  1. Accuracy: relative L2 error of rest-frame luminance, area-weighted,
//       e = sqrt( sum_k A_k (L(x_k) - L_ref,k)^2 / sum_k A_k L_ref,k^2 ),
//     over the patches k of a much finer reference solve (centroid x_k, area A_k), L(x_k) the
//     reflected luminance (cd m^-2) of the solution's patch under x_k (the lamp's emission is
//     exact in every solution and left out). For a uniform 10k-patch solve at the default
//     settings and for the settings under test.
//  2. Scaling: time per phase, links, rays, rays/s of the visibility phase against raw Embree
//     on rays of the same kind measured in the same run, peak memory and energy balance at
//     ~1k, ~10k, ~100k patches.
// Usage: bench_solve [max_patches=100000] [threads=0] [epsilon=default] [reference_patches=40000]
//                    [shadow_rays=default]
// Peak memory is the process's high-water mark (VmHWM): it only grows, so a row shows the peak of
// the largest solve so far; the reference (if any) runs last for that reason.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "io/formats/scene/scene_reader.hpp"
#include "io/guards/heap_reuse.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/cie.hpp"
#include "radiosity/solver.hpp"
#include "tests/support/cornell_variant.hpp"

using namespace relrad;

namespace {

/// The Cornell box at `patches` patches on 64 bins (the figures of README's Performance table
/// were taken on 64), without the example's own solver settings.
Scene cornell(int patches) {
  Diagnostics diagnostics;
  return load_scene_text(bench::cornell_variant_text(patches, 64), "cornell_box.json",
                         bench::cornell_dir(), diagnostics);
}

// Raw Embree throughput on segments of the solver's kind: between random points of random patch
// pairs that face each other, end patches ignored, in blocks of 1024 through
// RayEngine::occluded (rtcOccluded16), rays/s.
double raw_occlusion_rate(const PatchMesh& mesh, int threads) {
  const RayEngine engine(mesh);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> face(0, mesh.face_count() - 1);
  const int batch = 1024, batches = 2000;
  std::vector<std::vector<Ray>> rays(batches, std::vector<Ray>(batch));
  for (auto& b : rays)
    for (Ray& r : b) {
      int i, j;
      do {
        i = face(rng), j = face(rng);
      } while (mesh.normal(i).dot(mesh.centroid(j) - mesh.centroid(i)) <= 0.0 ||
               mesh.normal(j).dot(mesh.centroid(i) - mesh.centroid(j)) <= 0.0);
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

struct Probe {
  Eigen::Vector3d p, n;
  double area, luminance;
};

Eigen::VectorXd ybar(const WavelengthGrid& g) {
  Eigen::VectorXd y(g.bins());
  for (int b = 0; b < g.bins(); ++b)
    y[b] = cie_cumulative(g.upper_nm(b))[1] - cie_cumulative(g.lower_nm(b))[1];
  return y;
}

// Reflected rest-frame luminance of patch f, cd m^-2.
double patch_luminance(const Solution& s, const Eigen::VectorXd& y, int f) {
  return luminous_efficacy * s.reflected.row(f).cast<double>().dot(y) / std::numbers::pi;
}

std::vector<Probe> probes_of(const Solution& s) {
  const Eigen::VectorXd y = ybar(s.scene.grid);
  std::vector<Probe> out;
  for (int f = 0; f < s.scene.mesh.face_count(); ++f)
    out.push_back({s.scene.mesh.centroid(f), s.scene.mesh.normal(f), s.scene.mesh.area(f),
                   patch_luminance(s, y, f)});
  return out;
}

// The relative L2 error above; probes whose patch is not found (none expected) are skipped.
double relative_error(const Solution& s, const std::vector<Probe>& probes) {
  const Eigen::VectorXd y = ybar(s.scene.grid);
  const RayEngine engine(s.scene.mesh);
  std::vector<double> value(probes.size());
  tbb::parallel_for(std::size_t(0), probes.size(), [&](std::size_t k) {
    Ray r;
    r.origin = (probes[k].p + 1e-4 * probes[k].n).cast<float>();
    r.direction = (-probes[k].n).cast<float>();
    r.t_far = 2e-4f;
    const Hit h = engine.closest_hit(r);
    value[k] = h.face < 0 ? std::nan("") : patch_luminance(s, y, h.face);
  });
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < probes.size(); ++k) {
    if (!std::isfinite(value[k])) continue;
    const double d = value[k] - probes[k].luminance;
    num += probes[k].area * d * d;
    den += probes[k].area * probes[k].luminance * probes[k].luminance;
  }
  return std::sqrt(num / den);
}

Solution run(int patches, int threads, double epsilon, int shadow_rays) {
  SolverOptions opt;
  opt.threads = threads;
  if (epsilon > 0.0) opt.refine_epsilon = epsilon;
  if (shadow_rays > 0) opt.shadow_rays = shadow_rays;
  return solve_radiosity(cornell(patches), opt);
}

void print_row(const Solution& s, int threads, const char* label) {
  const SolverReport& r = s.report;
  const double raw = raw_occlusion_rate(s.scene.mesh, threads);
  const double vis = r.rays / std::max(r.visibility_seconds, 1e-9);
  std::printf("%-10s %8d %10lld %11lld %7.2f %7.2f %7.2f %7.2f %8.2f %8.2f %5.2f %7.0f %5d %8.5f\n",
              label, s.scene.mesh.face_count(), r.links, r.rays, r.form_factor_seconds,
              r.visibility_seconds, r.solve_seconds, r.total_seconds, vis / 1e6, raw / 1e6,
              vis / raw, r.peak_memory_mb, r.iterations, (r.absorbed_w + r.escaped_w) / r.emitted_w);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  relrad::keep_freed_heap_memory();  // as `relrad solve` does: the times are its times
  const int max_patches = argc > 1 ? std::atoi(argv[1]) : 100000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 0;
  const double epsilon = argc > 3 ? std::atof(argv[3]) : 0.0;
  const int reference_patches = argc > 4 ? std::atoi(argv[4]) : 40000;
  const int shadow_rays = argc > 5 ? std::atoi(argv[5]) : 0;
  const SolverOptions defaults;
  std::printf("settings: refine_epsilon %g, shadow_rays %d, refine_passes %d (default: %g, %d, %d)\n",
              epsilon > 0 ? epsilon : defaults.refine_epsilon,
              shadow_rays > 0 ? shadow_rays : defaults.shadow_rays, defaults.refine_passes,
              defaults.refine_epsilon, defaults.shadow_rays, defaults.refine_passes);
  std::printf("%-10s %8s %10s %11s %7s %7s %7s %7s %8s %8s %5s %7s %5s %8s\n", "run", "patches",
              "links", "rays", "links s", "vis s", "solve s", "total s", "vis Mr/s", "raw Mr/s",
              "ratio", "peak MB", "iters", "energy");
  std::vector<Solution> kept;
  for (int target : {1000, 10000, 100000}) {
    if (target > max_patches) break;
    Solution s = run(target, threads, epsilon, shadow_rays);
    print_row(s, threads, "scaling");
    if (target <= 10000 && reference_patches > 0) kept.push_back(std::move(s));
  }
  if (reference_patches > 0) {
    // The uniform 10k-patch solve at the default settings: the accuracy to reach.
    kept.push_back(run(10000, threads, 0.0, 0));
    // Reference: 4x the patches, 5/3 finer threshold, twice the shadow rays of the default.
    SolverOptions ref_opt;
    ref_opt.threads = threads;
    ref_opt.refine_epsilon = defaults.refine_epsilon * 0.6;
    ref_opt.shadow_rays = 2 * defaults.shadow_rays;
    const Solution ref = solve_radiosity(cornell(reference_patches), ref_opt);
    print_row(ref, threads, "reference");
    const std::vector<Probe> probes = probes_of(ref);
    for (std::size_t k = 0; k < kept.size(); ++k)
      std::printf("accuracy: %s %d patches: relative L2 luminance error %.4f (total %.2f s)\n",
                  k + 1 == kept.size() ? "uniform10k/default" : "scaling run",
                  kept[k].scene.mesh.face_count(), relative_error(kept[k], probes),
                  kept[k].report.total_seconds);
  }
  std::printf(
      "links s: link refinement + form factors + visibility; vis s: the shadow-ray casting alone;\n"
      "vis Mr/s: shadow rays / vis s; raw Mr/s: RayEngine::occluded (rtcOccluded16, end patches\n"
      "ignored) on random facing patch-to-patch segments of the same mesh, same thread count;\n"
      "ratio = vis / raw (issue 3 asks >= 0.5). energy: (absorbed + escaped) / emitted.\n");
}
