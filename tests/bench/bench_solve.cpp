// Benchmark (prints figures, not a test): Cornell-like box, 64 bins.
//  1. Accuracy: RMS difference of rest-frame luminance over the mean, at fixed surface points (vertex
//     reconstruction interpolated, what a view shows) against a much finer reference solve, for
//     a uniform 10k-patch solve at the default threshold and for faster settings.
//  2. Scaling: rays/s of the visibility phase vs raw Embree on the same kind of rays, links,
//     time and peak memory at ~1k, ~10k, ~100k patches.
// Usage: bench_solve [max_patches=100000] [threads=0] [epsilon=0.05] [reference_patches=40000]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "mesh/ray_engine.hpp"
#include "radiosity/cie.hpp"
#include "../radiosity/solver_scenes.hpp"

using namespace relrad;

namespace {

// Raw Embree throughput on segments of the same kind as the solver's: between random points of
// random patch pairs, with the two end patches ignored, 16-wide packets, rays/s.
double raw_occlusion_rate(const PatchMesh& mesh, int threads) {
  const RayEngine engine(mesh);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> face(0, mesh.face_count() - 1);
  const int batch = 1024, batches = 2000;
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

double edge_for(int patches) { return edge_for_patch_count(6.9, patches); }  // box ~6.9 m^2

struct Probe {
  Eigen::Vector3d p, n;
};

// Probe points: centroids of an independent ~20k-patch mesh of the box, light excluded.
std::vector<Probe> make_probes() {
  const Scene s = test::cornell_scene(edge_for(20000), 1);
  std::vector<Probe> out;
  for (int f = 0; f < s.mesh.face_count(); ++f)
    if (s.mesh.surface(f) != 5) out.push_back({s.mesh.centroid(f), s.mesh.normal(f)});
  return out;
}

// Rest-frame luminance (cd m^-2) at each probe: the solution's vertex reconstruction
// interpolated on the face under the probe, plus emission; NaN where no face is found.
std::vector<double> probe_luminance(const Solution& s, const std::vector<Probe>& probes) {
  const PatchMesh& m = s.scene.mesh;
  const WavelengthGrid& g = s.scene.grid;
  Eigen::VectorXd ybar(g.bins());
  for (int b = 0; b < g.bins(); ++b)
    ybar[b] = cie_cumulative(g.upper_nm(b))[1] - cie_cumulative(g.lower_nm(b))[1];
  const RayEngine engine(m);
  std::vector<double> out(probes.size());
  tbb::parallel_for(std::size_t(0), probes.size(), [&](std::size_t k) {
    Ray r;
    r.origin = (probes[k].p + 1e-4 * probes[k].n).cast<float>();
    r.direction = (-probes[k].n).cast<float>();
    r.t_far = 2e-4f;
    const Hit h = engine.closest_hit(r);
    if (h.face < 0) {
      out[k] = std::nan("");
      return;
    }
    const auto t = m.triangle(h.face);
    Eigen::VectorXd v = (1.0 - h.u - h.v) * s.vertex_reflected.row(t[0]).cast<double>() +
                        h.u * s.vertex_reflected.row(t[1]).cast<double>() +
                        h.v * s.vertex_reflected.row(t[2]).cast<double>();
    v += s.emitted.row(h.face).cast<double>().transpose();
    out[k] = luminous_efficacy * v.dot(ybar) / std::numbers::pi;
  });
  return out;
}

// RMS of the luminance difference over the probes, relative to the mean reference luminance
// (an image-style normalised RMS: dark corners count by their absolute error, not blown up).
double rms_relative(const std::vector<double>& x, const std::vector<double>& ref) {
  double sum = 0.0, mean = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (std::isfinite(x[k]) && std::isfinite(ref[k])) {
      sum += (x[k] - ref[k]) * (x[k] - ref[k]);
      mean += ref[k];
      ++n;
    }
  return n ? std::sqrt(sum / n) / (mean / n) : std::nan("");
}

Solution run(int patches, int threads, double epsilon) {
  SolverOptions opt;
  opt.threads = threads;
  if (epsilon > 0.0) opt.refine_epsilon = epsilon;
  return solve_radiosity(test::cornell_scene(edge_for(patches), 64), opt);
}

void print_row(const Solution& s, int threads, const char* label, double error) {
  const SolverReport& r = s.report;
  const double raw = raw_occlusion_rate(s.scene.mesh, threads);
  std::printf("%-10s %8d %10lld %11lld %8.2f %8.2f %7.2f %7.2f %7.2f %7.0f %5d %8.4f\n", label,
              s.scene.mesh.face_count(), r.links, r.rays, r.rays / r.visibility_seconds / 1e6,
              raw / 1e6, r.form_factor_seconds, r.solve_seconds, r.total_seconds,
              r.peak_memory_mb, r.iterations, error);
  std::printf("  energy (absorbed + escaped) / emitted = %.5f  (%g + %g of %g)\n", (r.absorbed_w + r.escaped_w) / r.emitted_w, r.absorbed_w, r.escaped_w, r.emitted_w);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const int max_patches = argc > 1 ? std::atoi(argv[1]) : 100000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 0;
  const double fast_epsilon = argc > 3 ? std::atof(argv[3]) : 0.05;
  const int reference_patches = argc > 4 ? std::atoi(argv[4]) : 40000;
  std::printf("%-10s %8s %10s %11s %8s %8s %7s %7s %7s %7s %5s %8s\n", "run", "patches",
              "links", "rays", "vis Mr/s", "raw Mr/s", "ff s", "solve s", "total s", "peak MB",
              "iters", "rms err");
  const std::vector<Probe> probes = make_probes();
  std::vector<double> ref;
  if (reference_patches > 0) {
    const Solution r = run(reference_patches, threads, 0.0);
    ref = probe_luminance(r, probes);
    print_row(r, threads, "reference", 0.0);
  }
  const auto error = [&](const Solution& s) {
    return ref.empty() ? std::nan("") : rms_relative(probe_luminance(s, probes), ref);
  };
  if (max_patches >= 10000) {
    const Solution u = run(10000, threads, 0.0);
    print_row(u, threads, "uniform10k", error(u));
  }
  for (int target : {1000, 10000, 100000}) {
    if (target > max_patches) break;
    const Solution s = run(target, threads, fast_epsilon);
    print_row(s, threads, "fast", target <= 20000 ? error(s) : std::nan(""));
  }
  std::printf("vis Mr/s: shadow rays / time of the ray casting phase; raw Mr/s: RayEngine::occluded\n"
              "(Embree rtcOccluded16) on random patch-to-patch segments of the same mesh.\n"
              "rms err: RMS difference of rest-frame luminance / mean luminance, at %zu surface points\n"
              "(vertex reconstruction) against the reference solve (%d patches, default epsilon).\n"
              "fast: refine_epsilon %.3g; uniform10k and reference: default refine_epsilon.\n",
              probes.size(), reference_patches, fast_epsilon);
}
