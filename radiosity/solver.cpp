#include "radiosity/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "mesh/refine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/corner_gather.hpp"
#include "radiosity/element_marks.hpp"
#include "radiosity/exit_rays.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/hierarchy.hpp"
#include "radiosity/link_transport.hpp"
#include "radiosity/node_open.hpp"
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

/// The bins that any patch emits in. Light never changes bin (no fluorescence), so the others
/// stay dark through every bounce: the measured Cornell lamp lights 29 of the 191 bins of
/// 0.9c's grid, and gathering only those is exact and 6x less work per link.
std::vector<int> lit_bins(const BinnedScene& s) {
  std::vector<int> lit;
  for (int k = 0; k < s.emitted.cols(); ++k)
    if ((s.emitted.col(k).array() > 0.0f).any()) lit.push_back(k);
  return lit;
}

/// s restricted to the columns `bins` (indices into s's bins, increasing).
BinnedScene take_bins(const BinnedScene& s, const std::vector<int>& bins) {
  if (static_cast<Eigen::Index>(bins.size()) == s.emitted.cols()) return s;
  BinnedScene out;
  const int k = static_cast<int>(bins.size());
  out.width.resize(k);
  out.rho.resize(s.rho.rows(), k);
  out.emitted.resize(s.emitted.rows(), k);
  for (int c = 0; c < k; ++c) {
    out.width[c] = s.width[bins[c]];
    out.rho.col(c) = s.rho.col(bins[c]);
    out.emitted.col(c) = s.emitted.col(bins[c]);
  }
  out.emission_w_m2 = s.emission_w_m2;  // the other bins emit nothing
  out.emitted_w = s.emitted_w;
  return out;
}

/// m (rows x bins.size()) spread to the columns `bins` of a rows x total matrix, zero elsewhere.
RowMatrix spread_bins(const RowMatrix& m, const std::vector<int>& bins, int total) {
  if (static_cast<int>(bins.size()) == total) return m;
  RowMatrix out = RowMatrix::Zero(m.rows(), total);
  for (std::size_t c = 0; c < bins.size(); ++c) out.col(bins[c]) = m.col(static_cast<Eigen::Index>(c));
  return out;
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

/// Per patch: largest reflectance over the bins (the oracle's receiver factor).
std::vector<double> max_reflectance(const Scene& scene, const BinnedScene& s) {
  std::vector<double> out(scene.mesh.face_count());
  for (int i = 0; i < scene.mesh.face_count(); ++i)
    out[i] = s.rho.row(scene.mesh.material(i)).maxCoeff();
  return out;
}

/// Per node: the largest radiosity of a patch inside, summed over bins (W m^-2).
std::vector<double> node_max_radiosity(const ClusterTree& tree, const RowMatrix& b,
                                       const Eigen::VectorXf& width) {
  std::vector<double> out(tree.node_count());
  for (int n = tree.node_count() - 1; n >= 0; --n) {
    const ClusterNode& node = tree.node(n);
    out[n] = node.leaf() ? b.row(node.patch).cast<double>().dot(width.cast<double>())
                         : std::max(out[node.child[0]], out[node.child[1]]);
  }
  return out;
}

/// Per patch, its row of b summed over the bins (b in W m^-2 nm^-1, width in nm): W m^-2.
std::vector<double> bin_sums(const RowMatrix& b, const Eigen::VectorXf& width) {
  const Eigen::VectorXd w = width.cast<double>();
  std::vector<double> out(b.rows());
  for (Eigen::Index i = 0; i < b.rows(); ++i) out[i] = b.row(i).cast<double>().dot(w);
  return out;
}

/// Largest correction of the radiosity weighting. Where a source's weights show a receiver
/// next to nothing (5.7e-14 W m^-2 from a cluster of the classroom's wall and box files whose
/// rays saw 0.064), seen / shown is noise: unclamped it made one link's factor 6.6e8 and the
/// iteration diverge. On the classroom's 40k + 3-split setting 1,365 links are above 8, and
/// they carry 0.67 W m^-2 of irradiance in all, so the clamp changes no figure.
constexpr float max_seen_over_shown = 8.0f;

/// Radiosity weighting (SolverOptions::radiosity_weighted): each link from a cluster carries
/// the transport its rays saw, where the source's radiosity lay under the earlier solve b,
/// instead of the radiosity the transport shows from the source (its mean, projected or per
/// class) times the mean geometry: its factor is scaled by seen / shown. The two differ where
/// a cluster's bright part is nearer the receiver than its mean (the floor under the lamp seen
/// from the ceiling above it), a systematic loss that only finer links removed. The scale is
/// at most max_seen_over_shown.
void weight_links_by_radiosity(LinkTransport& transport, LinkSet& links,
                               const LinkTransport::RowMatrix& b) {
  if (links.source_seen.empty()) return;
  const std::vector<float> shown = transport.shown_radiosity(b);
  tbb::parallel_for(tbb::blocked_range<long long>(0, links.size(), 4096),
                    [&](const tbb::blocked_range<long long>& r) {
                      for (long long l = r.begin(); l != r.end(); ++l)
                        if (links.source_seen[l] >= 0.0f && shown[l] > 0.0f)
                          links.factor[l] *= std::min(links.source_seen[l] / shown[l],
                                                      max_seen_over_shown);
                    });
  std::vector<float>().swap(links.source_seen);
}

/// Residual (power changed by a sweep over the emitted power) beyond which iterate stops as
/// diverged.
constexpr double max_sweep_change = 1e3;

/// Jacobi iterations b = E + rho H(b) from the given b; h holds the last gathered irradiance.
/// extrapolate: at the end, add the geometric tail of the slowest mode, lambda / (1 - lambda)
/// times the last change (lambda the last residual ratio, at most 0.9): Jacobi from E rises
/// monotonically with the change shrinking by about lambda per sweep (0.5-0.55 on the Cornell
/// box), so the tail brings b closer to the fixed point than another sweep would. For a pass
/// whose b only seeds the next pass; h is then not updated to match. false: it diverged
/// (max_sweep_change), b and h are then meaningless.
bool iterate(const Scene& scene, const BinnedScene& binned, LinkTransport& transport,
             const SolverOptions& options, bool extrapolate, RowMatrix& b, RowMatrix& h,
             SolverReport& report, const std::function<void(double)>& progress) {
  const PatchMesh& mesh = scene.mesh;
  const int n = mesh.face_count();
  RowMatrix next(n, b.cols());
  std::vector<double> change(n);
  report.stop_reason = "iteration cap";
  double last = 0.0, ratio = 0.0;
  int done = 0;
  for (int it = 0; it < options.max_iterations; ++it) {
    transport.apply(b, h);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
      for (int i = r.begin(); i != r.end(); ++i) {
        next.row(i) = binned.emitted.row(i) + binned.rho.row(mesh.material(i)).cwiseProduct(h.row(i));
        change[i] = mesh.area(i) * (next.row(i) - b.row(i)).cwiseAbs().cast<double>().dot(
                                       binned.width.cast<double>());
      }
    });
    b.swap(next);
    double residual = 0.0;
    for (double c : change) residual += c;  // fixed order: thread-count independent
    report.iterations += 1;
    report.residual = residual / binned.emitted_w;
    ratio = done > 0 && last > 0.0 ? report.residual / last : 0.0;
    last = report.residual;
    ++done;
    progress(std::clamp(std::log(std::max(report.residual, 1e-300)) / std::log(options.tolerance),
                        0.0, 1.0));
    if (report.residual <= options.tolerance) {
      report.stop_reason = "converged";
      break;
    }
    // A sweep changes the radiosity's power by at most the emitted power times the
    // interreflection gain (a few, for reflectances below 0.9): far beyond that, or not a
    // number, the iteration is growing without bound.
    if (!(report.residual < max_sweep_change)) return false;
  }
  if (!extrapolate || done < 2 || !(ratio > 0.0 && ratio < 1.0)) return true;
  const float w = static_cast<float>(std::min(ratio, 0.9) / (1.0 - std::min(ratio, 0.9)));
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) b.row(i) += w * (b.row(i) - next.row(i));
  });
  return true;
}

[[noreturn]] void throw_diverged(const SolverReport& report) {
  throw std::runtime_error("the radiosity iteration diverged (a sweep changed the power by " +
                           std::to_string(report.residual) + " times the emitted power after " +
                           std::to_string(report.iterations) +
                           " iterations); no solution is written");
}

/// The scene's mean radiosity estimate, W m^-2 summed over bins: emitted power over area, times
/// the interreflection gain 1 / (1 - mean reflectance). The scale of every error threshold.
double reference_radiosity(const Scene& scene, const BinnedScene& binned) {
  return binned.emitted_w / scene.mesh.total_area() / (1.0 - mean_reflectance(scene, binned));
}

/// The meshing's mean patch area, m^2 (elements of one patch count once).
double mean_patch_area(const PatchMesh& mesh) {
  int patches = 0;
  for (int f = 0; f < mesh.face_count(); ++f) patches = std::max(patches, mesh.patch(f) + 1);
  return patches > 0 ? mesh.total_area() / patches : 0.0;
}

/// Diagonal of the mesh's bounding box, m.
double scene_diagonal(const PatchMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (int v = 0; v < mesh.vertex_count(); ++v) box.extend(mesh.point(v));
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

/// What a round's last links tell about the variation inside each element (element_marks.hpp).
struct RoundMarks {
  std::vector<double> gradient;  // per element: irradiance gradient, W m^-3 (or empty)
  std::vector<double> penumbra;  // per element: irradiance of its partly visible links, W m^-2
};

/// One round of the solve on the current mesh: cluster tree, link passes, iterations from b.
/// Round 0 runs options.refine_passes passes (the first from emission estimates); later rounds
/// one BF pass from the previous round's radiosities. With exits, the exit fractions are
/// measured on this mesh.
void solve_round(const Scene& scene, const BinnedScene& binned, const SolverOptions& options,
                 int round, RowMatrix& b, RowMatrix& h, SolverReport& report, Exits* exits,
                 const std::function<void(const char*, double)>& progress,
                 RoundMarks* marks = nullptr, RowMatrix* corners = nullptr) {
  const PatchMesh& mesh = scene.mesh;
  const int n = mesh.face_count();
  const auto t_setup = Clock::now();
  const RayEngine engine(mesh);
  const std::vector<double> rho_max = max_reflectance(scene, binned);
  // Covered: closed within the gap at which the meshing counts a face as covering a plane.
  const double covered_m = covering_gap_of_diagonal * scene_diagonal(mesh);
  const RayReach reach = options.open_push_rays > 0
                             ? ray_reach(mesh, engine, options.open_push_rays, options.seed ^ 0x09e4ULL)
                             : RayReach{};
  const std::vector<double> open = open_fractions(reach, covered_m);
  const ClusterTree tree(mesh, binned.emission_w_m2, rho_max, options.class_links);
  const std::vector<double> node_open =
      reach.per > 0 && options.enclosure_scale > 0.0
          ? node_open_fractions(tree, reach, covered_m, options.enclosure_scale)
          : std::vector<double>{};
  const std::vector<double> node_spread =
      reach.per > 0 && options.spread_link_factor > 0.0
          ? node_open_spread(tree, reach, covered_m, options.enclosure_scale)
          : std::vector<double>{};
  report.form_factor_seconds += seconds_since(t_setup);  // BVH and cluster tree builds
  LinkOptions lo;
  // Cluster ends drawn by open fraction, floored at one open ray's worth so that every patch
  // keeps a chance and the estimate stays unbiased.
  std::vector<double> sample_weight;
  if (options.open_sampling && options.open_push_rays > 0 && !open.empty()) {
    const double floor = 1.0 / options.open_push_rays;
    sample_weight.resize(open.size());
    for (std::size_t i = 0; i < open.size(); ++i) sample_weight[i] = std::max(open[i], floor);
    lo.sample_weight = sample_weight;
  }
  lo.node_spread = node_spread;
  lo.spread_factor = options.spread_link_factor;
  lo.b_reference = reference_radiosity(scene, binned);
  lo.b_ambient = lo.b_reference * mean_reflectance(scene, binned);
  if (options.area_weighted_links) {
    lo.receiver_area_m2 = mean_patch_area(mesh);
  }
  lo.shadow_rays = options.shadow_rays;
  lo.penumbra_rays = options.penumbra_rays;
  lo.heavy_link_rays = options.heavy_link_rays;
  lo.kernel_weighted_visibility = options.kernel_weighted_visibility;
  lo.variation_weighted = options.variation_weighted;
  lo.seed = options.seed;
  lo.visibility_epsilon = options.visibility_epsilon;
  lo.emitter_factor = options.emitter_factor();
  lo.check_links = options.check_links;
  // Pass 1: coarse links from emission estimates; pass 2 (BF refinement): links rebuilt from
  // the pass-1 radiosities at the requested threshold, solved from the pass-1 solution.
  const int passes = round == 0 ? options.refine_passes : 1;
  // With subdivision each round names itself, so the bar's return to 0 reads as a new round.
  const std::string prefix =
      options.refine_rounds > 0 ? "round " + std::to_string(round + 1) + ": " : "";
  const std::string form_factors = prefix + "form factors", solve = prefix + "solve";
  PairCache earlier;  // the previous pass's pairs: same seed and rays, so reused exactly
  for (int pass = 0; pass < passes; ++pass) {
    const bool last = pass + 1 == passes;
    const auto t_ff = Clock::now();
    std::vector<double> node_b, patch_b;
    if (pass > 0 || round > 0) {
      node_b = node_max_radiosity(tree, b, binned.width);
      if (options.radiosity_weighted) patch_b = bin_sums(b, binned.width);
    }
    lo.node_radiosity = node_b;
    lo.patch_radiosity = patch_b;
    lo.epsilon = last ? options.refine_epsilon : options.refine_epsilon * options.first_pass_factor;
    lo.reuse = pass > 0 ? &earlier : nullptr;
    lo.keep_pairs = !last;
    LinkSet links = build_links(mesh, tree, engine, lo,
                                [&](double f) { progress(form_factors.c_str(), f); });
    earlier = std::move(links.pairs);
    report.links = links.size();
    if (last) {
      std::vector<long long> per = links_per_patch(tree, links);
      std::sort(per.begin(), per.end());
      if (!per.empty())
        for (int q = 0; q < 4; ++q)
          report.links_per_element[q] =
              per[std::min(per.size() - 1, static_cast<std::size_t>(std::array{0.5, 0.9, 0.99, 1.0}[q] * per.size()))];
    }
    report.rays += links.rays;
    report.visibility_seconds += links.visibility_seconds;
    report.form_factor_seconds += seconds_since(t_ff);
    const auto t_solve = Clock::now();
    const std::span<const float> width(binned.width.data(), binned.width.size());
    std::optional<LinkTransport> transport;
    transport.emplace(tree, links, width, options.gradient_push, open, node_open);
    weight_links_by_radiosity(*transport, links, b);
    // Earlier passes only feed the oracle's radiosity estimates: 1 % of the emitted power is
    // far below the refinement threshold's resolution, and the last pass starts from them.
    SolverOptions pass_options = options;
    if (!last) pass_options.tolerance = std::max(options.tolerance, 1e-2);
    const RowMatrix b0 = node_open.empty() ? RowMatrix() : b;
    const auto progress_solve = [&](double f) { progress(solve.c_str(), f); };
    if (!iterate(scene, binned, *transport, pass_options, !last, b, h, report, progress_solve)) {
      // Links whose form factors sum above 1 / rho somewhere (near-field quadrature) can make
      // a growing mode once the enclosure weights gather a cluster's light onto a few open
      // parts: that pass runs again with the patches' own weights.
      if (node_open.empty()) throw_diverged(report);
      ++report.plain_push_passes;
      b = b0;
      transport.emplace(tree, links, width, options.gradient_push, open);
      if (!iterate(scene, binned, *transport, pass_options, !last, b, h, report, progress_solve))
        throw_diverged(report);
    }
    if (last && corners) *corners = corner_irradiance_change(mesh, tree, links, b);
    if (last && marks) {
      if (options.gradient_marks) marks->gradient = transport->patch_irradiance_gradient(b, n);
      if (options.penumbra_marks) marks->penumbra = transport->patch_penumbra_irradiance(b, n);
    }
    report.solve_seconds += seconds_since(t_solve);
  }
  if (exits && options.escape_rays > 0) {
    std::vector<double> power = bin_sums(b, binned.width);
    for (int i = 0; i < n; ++i) power[i] *= mesh.area(i);
    *exits = exit_fractions(mesh, engine, options.escape_rays, power, options.seed);
  }
}

/// Per patch, its reflectance weighted by its bin-summed irradiance h (bin widths as weights):
/// what turns an irradiance variation into a reflected-radiosity one. 0 where nothing arrives.
std::vector<double> effective_reflectance(const Scene& scene, const BinnedScene& binned,
                                          const RowMatrix& h) {
  std::vector<double> out(scene.mesh.face_count(), 0.0);
  for (int f = 0; f < scene.mesh.face_count(); ++f) {
    double in = 0.0, reflected = 0.0;
    for (int k = 0; k < h.cols(); ++k) {
      const double e = static_cast<double>(binned.width[k]) * h(f, k);
      in += e;
      reflected += e * binned.rho(scene.mesh.material(f), k);
    }
    out[f] = in > 0.0 ? reflected / in : 0.0;
  }
  return out;
}

/// Rows of m for the faces of a refined mesh: each child starts from its parent's value.
RowMatrix take_rows(const RowMatrix& m, const std::vector<int>& parent) {
  RowMatrix out(static_cast<int>(parent.size()), m.cols());
  for (std::size_t k = 0; k < parent.size(); ++k) out.row(static_cast<int>(k)) = m.row(parent[k]);
  return out;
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

  const int bins = scene.grid.bins();
  BinnedScene binned = bin_scene(scene);
  const std::vector<int> lit = lit_bins(binned);
  binned = take_bins(binned, lit);
  SolverReport report;
  report.method = "two-sided hierarchical radiosity with clustering (BF refinement), "
                  "Jacobi gathering";
  if (options.refine_rounds > 0) report.method += ", element subdivision";
  report.tolerance = options.tolerance;
  report.max_iterations = options.max_iterations;
  report.threads = threads;
  report.seed = options.seed;
  report.emitted_w = binned.emitted_w;

  RowMatrix b = binned.emitted, h = RowMatrix::Zero(scene.mesh.face_count(), binned.emitted.cols());
  RowMatrix corners;  // per face corner: its irradiance change (corner_gather.hpp), lit bins
  Exits exits{std::vector<double>(scene.mesh.face_count(), 0.0),
              std::vector<double>(scene.mesh.face_count(), 0.0)};
  if (scene.mesh.face_count() > 0 && binned.emitted_w > 0.0) {
    // Rounds that only decide where to split run at a coarser link threshold (their links
    // are rebuilt next round anyway); the mesh they end with is solved once more at the
    // threshold asked for.
    SolverOptions coarse = options;
    coarse.refine_epsilon *= options.round_epsilon_factor;
    coarse.emitter_epsilon *= options.round_epsilon_factor;
    for (int round = 0;; ++round) {
      const bool more = round < options.refine_rounds &&
                        scene.mesh.face_count() < options.max_elements;
      const bool final_pass = !more || options.round_epsilon_factor == 1.0;
      // Exits (escaped and back-absorbed power, for the report) only where the solve may end.
      RoundMarks inside;
      solve_round(scene, binned, final_pass ? options : coarse, round, b, h, report,
                  final_pass ? &exits : nullptr, progress, more ? &inside : nullptr,
                  options.corner_gather && final_pass ? &corners : nullptr);
      if (!more) break;
      const std::vector<double> within =
          variation_across(scene.mesh, inside.gradient, inside.penumbra,
                           effective_reflectance(scene, binned, h));
      const std::vector<unsigned char> marks = mark_radiosity_jumps(
          scene.mesh, bin_sums(b, binned.width), options.element_epsilon * reference_radiosity(scene, binned),
          options.min_element_for(scene_diagonal(scene.mesh)), within,
          options.area_weighted_marks ? mean_patch_area(scene.mesh) : 0.0,
          std::clamp(options.split_levels, 1, static_cast<int>(split_levels_range.max)));
      // A face split l times becomes 4^l faces (closure bisections of its neighbours come on
      // top, as they did for one split, which counted 4 per mark).
      long long added = 0;
      for (unsigned char l : marks) added += l > 0 ? 1LL << (2 * l) : 0;
      if (added == 0 || scene.mesh.face_count() + added > options.max_elements) {
        if (!final_pass) solve_round(scene, binned, options, round + 1, b, h, report, &exits,
                                     progress, nullptr, options.corner_gather ? &corners : nullptr);
        break;
      }
      RefinedMesh refined = refine_levels(scene.mesh, marks);
      b = take_rows(b, refined.parent);
      h = take_rows(h, refined.parent);
      scene.mesh = std::move(refined.mesh);
      if (options.before_round)
        options.before_round(scene.mesh.face_count(), scene.mesh.vertex_count());
      binned = take_bins(bin_scene(scene), lit);
      report.refine_rounds = round + 1;
    }
  } else {
    report.stop_reason = "converged";
  }
  const PatchMesh& mesh = scene.mesh;
  const int n = mesh.face_count();
  const bool with_corners = corners.rows() == 3 * static_cast<Eigen::Index>(n);
  if (with_corners) {  // the corners' reflected radiosity, on the lit bins still
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        const Eigen::Index r = 3 * static_cast<Eigen::Index>(i) + k;
        corners.row(r) = binned.rho.row(mesh.material(i)).cwiseProduct(h.row(i) + corners.row(r));
      }
    corners = spread_bins(corners, lit, bins);
  }
  b = spread_bins(b, lit, bins);
  h = spread_bins(h, lit, bins);
  binned = bin_scene(scene);

  const Eigen::VectorXd width = binned.width.cast<double>();
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd hi = h.row(i).cast<double>().transpose();
    const Eigen::VectorXd rho = binned.rho.row(mesh.material(i)).cast<double>().transpose();
    report.absorbed_w += mesh.area(i) * (Eigen::VectorXd::Ones(bins) - rho).cwiseProduct(hi).dot(width);
    const double leaving = mesh.area(i) * b.row(i).cast<double>().transpose().dot(width);
    report.escaped_w += exits.escape[i] * leaving;
    report.absorbed_back_w += exits.back[i] * leaving;
  }

  report.absorbed_w += report.absorbed_back_w;

  // Each patches x bins matrix is freed once used: with the corners' 3 per patch and bin the
  // reconstruction is the solve's last peak at thousands of bins (bench_memory).
  b = RowMatrix();
  Solution solution;
  solution.emitted = binned.emitted;
  {
    RowMatrix reflected(n, bins);
    for (int i = 0; i < n; ++i)
      reflected.row(i) = binned.rho.row(mesh.material(i)).cwiseProduct(h.row(i));
    h = RowMatrix();
    solution.reflected = reflected;
  }
  progress("reconstruct", 0.0);
  solution.vertex_reflected = with_corners
                                  ? reconstruct_from_corners(mesh, solution.reflected, corners)
                                  : reconstruct_vertices(mesh, solution.reflected);
  corners = RowMatrix();
  progress("reconstruct", 1.0);
  solution.scene = std::move(scene);
  report.total_seconds = seconds_since(t_start);

  report.peak_memory_mb = peak_memory_mb();
  solution.report = report;
  return solution;
}

SolverOptions with_scene_settings(SolverOptions options, const SceneSolverSettings& scene,
                                  const std::function<bool(const char*)>& overridden) {
  auto take = [&](const char* name, const auto& value, auto& field) {
    if (value && !overridden(name)) field = *value;
  };
  take("link_threshold", scene.link_threshold, options.refine_epsilon);
  take("emitter_link_threshold", scene.emitter_link_threshold, options.emitter_epsilon);
  take("refine_rounds", scene.refine_rounds, options.refine_rounds);
  take("refine_jump", scene.refine_jump, options.element_epsilon);
  take("split_levels", scene.split_levels, options.split_levels);
  take("min_element_m", scene.min_element_m, options.min_element_m);
  take("max_elements", scene.max_elements, options.max_elements);
  take("area_weighted_links", scene.area_weighted_links, options.area_weighted_links);
  return options;
}

}  // namespace relrad
