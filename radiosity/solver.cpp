#include "radiosity/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include "mesh/ray_engine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/hierarchy.hpp"
#include "radiosity/reconstruct.hpp"

namespace relrad {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Peak resident memory of the process, MB: VmHWM from /proc, else getrusage.
double peak_memory_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

/// Per-bin inputs: reflectance per material and emitted exitance per patch, both bin averages.
struct BinnedScene {
  RowMatrix rho;       // materials x bins, dimensionless
  RowMatrix emitted;   // patches x bins, W m^-2 nm^-1
  Eigen::VectorXf width;  // nm
  std::vector<double> emission_w_m2;  // per patch, summed over bins
  double emitted_w = 0.0;
};

BinnedScene bin_scene(const Scene& scene) {
  const WavelengthGrid& g = scene.grid;
  const int bins = g.bins(), n = scene.mesh.face_count();
  const int materials = static_cast<int>(scene.materials.size());
  BinnedScene s;
  s.width.resize(bins);
  for (int b = 0; b < bins; ++b) s.width[b] = static_cast<float>(g.width_nm(b));
  s.rho.resize(materials, bins);
  RowMatrix exitance = RowMatrix::Zero(materials, bins);
  for (int m = 0; m < materials; ++m)
    for (int b = 0; b < bins; ++b) {
      const Material& mat = scene.materials[m];
      s.rho(m, b) = static_cast<float>(
          std::clamp(mat.reflectance.average(g.lower_nm(b), g.upper_nm(b)), 0.0, 1.0));
      if (mat.emission)
        exitance(m, b) = static_cast<float>(std::numbers::pi *
                                            mat.emission->average(g.lower_nm(b), g.upper_nm(b)));
    }
  s.emitted.resize(n, bins);
  s.emission_w_m2.resize(n);
  for (int i = 0; i < n; ++i) {
    s.emitted.row(i) = exitance.row(scene.mesh.material(i));
    s.emission_w_m2[i] = s.emitted.row(i).cast<double>().dot(s.width.cast<double>());
    s.emitted_w += scene.mesh.area(i) * s.emission_w_m2[i];
  }
  return s;
}

/// Emission-weighted mean reflectance of the scene (capped at 0.95): sets the ambient estimate.
double mean_reflectance(const Scene& scene, const BinnedScene& s) {
  Eigen::VectorXd spectrum = Eigen::VectorXd::Zero(s.width.size());
  for (int i = 0; i < scene.mesh.face_count(); ++i)
    spectrum += scene.mesh.area(i) * (s.emitted.row(i).cast<double>().transpose().cwiseProduct(
                                         s.width.cast<double>()));
  double rho = 0.0;
  for (int i = 0; i < scene.mesh.face_count(); ++i)
    rho += scene.mesh.area(i) * s.rho.row(scene.mesh.material(i)).cast<double>().dot(spectrum);
  return std::min(0.95, rho / (scene.mesh.total_area() * std::max(spectrum.sum(), 1e-300)));
}

/// Fraction of each patch's cosine-weighted hemisphere that escapes the scene (stratified rays).
std::vector<double> escape_fractions(const PatchMesh& mesh, const RayEngine& engine, int rays,
                                     std::uint64_t seed) {
  const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(std::max(rays, 1)))));
  std::vector<double> out(mesh.face_count(), 0.0);
  tbb::parallel_for(0, mesh.face_count(), [&](int i) {
    const Eigen::Vector3d n = mesh.normal(i);
    const Eigen::Vector3d t = n.unitOrthogonal(), b = n.cross(t);
    const auto tri = mesh.triangle(i);
    std::vector<Ray> batch(side * side);
    for (int k = 0; k < side * side; ++k) {
      const auto u = [&](int c) { return hash_uniform(seed ^ 0x5eedULL, i, k, c); };
      const double u1 = (k / side + u(0)) / side, u2 = (k % side + u(1)) / side;
      const double r = std::sqrt(u1), phi = 2.0 * std::numbers::pi * u2;
      const Eigen::Vector3d dir = r * std::cos(phi) * t + r * std::sin(phi) * b +
                                  std::sqrt(std::max(0.0, 1.0 - u1)) * n;
      const Eigen::Vector3d p = sample_triangle_stratum(mesh.point(tri[0]), mesh.point(tri[1]),
                                                        mesh.point(tri[2]), k, u(2), u(3));
      batch[k].origin = p.cast<float>();
      batch[k].direction = dir.cast<float>();
      batch[k].t_near = 1e-6f;
      batch[k].ignore0 = i;
    }
    std::vector<unsigned char> hit(batch.size());
    engine.occluded(batch, hit);
    out[i] = static_cast<double>(std::count(hit.begin(), hit.end(), 0)) / batch.size();
  });
  return out;
}

/// Area-weighted radiosity of every cluster node, bottom-up (children follow parents).
void pull(const ClusterTree& tree, const RowMatrix& b, RowMatrix& node_b) {
  for (int n = tree.node_count() - 1; n >= 0; --n) {
    const ClusterNode& node = tree.node(n);
    if (node.leaf()) {
      node_b.row(n) = b.row(node.patch);
    } else {
      const ClusterNode& c0 = tree.node(node.child[0]);
      const ClusterNode& c1 = tree.node(node.child[1]);
      const float w0 = static_cast<float>(c0.area / node.area);
      node_b.row(n) = w0 * node_b.row(node.child[0]) + (1.0f - w0) * node_b.row(node.child[1]);
      (void)c1;
    }
  }
}

}  // namespace

Solution solve_radiosity(Scene scene, const SolverOptions& options) {
  const auto t_start = Clock::now();
  const int threads =
      options.threads > 0 ? options.threads
                          : static_cast<int>(tbb::global_control::active_value(
                                tbb::global_control::max_allowed_parallelism));
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
  const auto progress = [&](const char* phase, double f) {
    if (options.progress) options.progress(phase, f);
  };

  const PatchMesh& mesh = scene.mesh;
  const int n = mesh.face_count(), bins = scene.grid.bins();
  BinnedScene binned = bin_scene(scene);
  SolverReport report;
  report.method = "hierarchical radiosity with clustering (patch receivers, cluster sources), "
                  "Jacobi gathering";
  report.tolerance = options.tolerance;
  report.max_iterations = options.max_iterations;
  report.threads = threads;
  report.seed = options.seed;
  report.emitted_w = binned.emitted_w;

  RowMatrix b = binned.emitted, h = RowMatrix::Zero(n, bins);
  std::vector<double> escape(n, 0.0);
  if (n > 0 && binned.emitted_w > 0.0) {
    const auto t_ff = Clock::now();
    const RayEngine engine(mesh);
    const ClusterTree tree(mesh, binned.emission_w_m2);
    const double rho = mean_reflectance(scene, binned);
    LinkOptions lo;
    lo.epsilon = options.refine_epsilon;
    lo.b_reference = binned.emitted_w / mesh.total_area() / (1.0 - rho);
    lo.b_ambient = lo.b_reference * rho;
    lo.shadow_rays = options.shadow_rays;
    lo.seed = options.seed;
    const LinkSet links = build_links(mesh, tree, engine, lo,
                                      [&](double f) { progress("form factors", f); });
    report.links = links.size();
    report.rays = links.rays;
    report.form_factor_seconds = seconds_since(t_ff);

    const auto t_solve = Clock::now();
    RowMatrix node_b(tree.node_count(), bins), next(n, bins);
    std::vector<double> change(n);
    report.stop_reason = "iteration cap";
    for (int it = 0; it < options.max_iterations; ++it) {
      pull(tree, b, node_b);
      tbb::parallel_for(tbb::blocked_range<int>(0, n, 64), [&](const tbb::blocked_range<int>& r) {
        Eigen::RowVectorXf gathered(bins);
        for (int i = r.begin(); i != r.end(); ++i) {
          gathered.setZero();
          for (long long k = links.offsets[i]; k < links.offsets[i + 1]; ++k)
            gathered += links.factor[k] * node_b.row(links.source[k]);
          h.row(i) = gathered;
          next.row(i) = binned.emitted.row(i) +
                        binned.rho.row(mesh.material(i)).cwiseProduct(gathered);
          change[i] = mesh.area(i) *
                      (next.row(i) - b.row(i)).cwiseAbs().cast<double>().dot(
                          binned.width.cast<double>());
        }
      });
      b.swap(next);
      double residual = 0.0;
      for (double c : change) residual += c;  // fixed order: thread-count independent
      report.iterations = it + 1;
      report.residual = residual / binned.emitted_w;
      progress("solve", std::clamp(std::log(std::max(report.residual, 1e-300)) /
                                       std::log(options.tolerance), 0.0, 1.0));
      if (report.residual <= options.tolerance) {
        report.stop_reason = "converged";
        break;
      }
    }
    report.solve_seconds = seconds_since(t_solve);
    if (options.escape_rays > 0) escape = escape_fractions(mesh, engine, options.escape_rays, options.seed);
  } else {
    report.stop_reason = "converged";
  }

  const Eigen::VectorXd width = binned.width.cast<double>();
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd hi = h.row(i).cast<double>().transpose();
    const Eigen::VectorXd rho = binned.rho.row(mesh.material(i)).cast<double>().transpose();
    report.absorbed_w += mesh.area(i) * (Eigen::VectorXd::Ones(bins) - rho).cwiseProduct(hi).dot(width);
    report.escaped_w += mesh.area(i) * escape[i] * b.row(i).cast<double>().transpose().dot(width);
  }

  Solution solution;
  solution.emitted = binned.emitted;
  RowMatrix reflected(n, bins);
  for (int i = 0; i < n; ++i)
    reflected.row(i) = binned.rho.row(mesh.material(i)).cwiseProduct(h.row(i));
  solution.reflected = reflected;
  progress("reconstruct", 0.0);
  solution.vertex_reflected = reconstruct_vertices(mesh, solution.reflected);
  progress("reconstruct", 1.0);
  solution.scene = std::move(scene);
  report.total_seconds = seconds_since(t_start);
  report.peak_memory_mb = peak_memory_mb();
  solution.report = report;
  return solution;
}

}  // namespace relrad
