// The spectral radiosity solve B = E + rho F B in the scene frame, all bins at once.
#pragma once

#include <functional>

#include "radiosity/solution.hpp"

namespace relrad {

/// Solver settings.
struct SolverOptions {
  /// Stop when the power changed by one iteration (the residual of B = E + rho F B, summed over
  /// patches and bins, W) falls below tolerance x the emitted power.
  double tolerance = 1e-4;
  int max_iterations = 100;
  /// TBB worker threads; 0 = all cores.
  int threads = 0;
  /// Seed of the counter-based random streams (shadow rays, cluster samples).
  unsigned long long seed = 1;
  /// Link refinement threshold (dimensionless): a receiver gathers from a whole cluster when
  /// the cluster's estimated irradiance contribution (upper form-factor estimate x its emitted
  /// plus estimated reflected radiosity) is at most refine_epsilon x the scene's mean radiosity;
  /// otherwise the cluster is split, down to single patches. Smaller is more accurate and costs
  /// more links (roughly 1 / refine_epsilon links per patch).
  double refine_epsilon = 0.005;
  /// The link threshold of links whose source holds an emitter (the same scale; 0: refine_
  /// epsilon; above it: refine_epsilon). Direct light needs finer links than interreflection:
  /// a window's light grazing the ceiling past a luminaire's housing, or a lamp's past a
  /// desk, leaves a shadow that a link to the whole ceiling cluster spreads over its parts.
  /// The classroom at 40k patches and one round of up to 3 splits, against the path tracer:
  /// refine_epsilon 0.02 alone 0.0487 in 30.3 s wall; 0.03 with this 0.009, 0.0445 in 31.0 s;
  /// with 0.005, 0.0425 in 34.6 s (0.007 alone: 0.0415 in 44 s). The Cornell box's one small
  /// lamp is linked element to element at any threshold: its figures hardly move.
  double emitter_epsilon = 0.0;
  /// LinkOptions::emitter_factor for these thresholds: refine_epsilon / emitter_epsilon, >= 1.
  double emitter_factor() const {
    return emitter_epsilon > 0.0 && emitter_epsilon < refine_epsilon ? refine_epsilon / emitter_epsilon
                                                                      : 1.0;
  }
  /// Link refinement passes: 1 refines from emission estimates only; 2 first solves with
  /// refine_epsilon x first_pass_factor, then rebuilds the links from that solution's
  /// radiosities (BF refinement) and solves again from it.
  int refine_passes = 2;
  double first_pass_factor = 16.0;
  /// Weight the oracle's transport estimate by the kernel's relative variation over the pair
  /// (LinkOptions::variation_weighted): far links get coarser.
  bool variation_weighted = false;
  /// From the second pass (or round) on, a link from a cluster carries the radiosity its own
  /// shadow rays found at their source ends under the earlier solve, against what the
  /// transport shows from the cluster (LinkOptions::patch_radiosity, LinkSet::source_seen).
  /// Without it a cluster sends its mean radiosity with its mean form factor and every
  /// receiver above a cluster's bright part is short: the measured Cornell box's ceiling
  /// 0.5-1.4% low at every setting, a closed box losing 0.6% of its power at threshold 0.05
  /// (0.2% with it). 3-8% more solve time (cluster pairs are cast again in the second pass).
  bool radiosity_weighted = true;
  /// Push a cluster's irradiance to its parts along the gradient of its links' kernels
  /// (LinkTransport), not uniformly. With the open-fraction push (open_push_rays) it lowers the
  /// Cornell error against the path tracer from 0.046 to 0.044 at 10k patches; without it,
  /// the closed box of Energy.ClosedBoxConservesAtEveryRefinementThreshold missed its balance
  /// by 0.6% (covered parts kept light that their cluster then radiated as if open).
  bool gradient_push = true;
  /// Clusters of at most 16 distinct normals (boxes, desks, a room of axis-aligned furniture)
  /// take links whatever way their patches face, sharing each link among their normal
  /// classes by the link's own rays (ClassTransport). Off: such a cluster is split down to
  /// parts that all face the other end, as every non-flat cluster is. On the classroom
  /// (epsilon 0.02) it cut the links from 15.7 M to 2.5 M and the solve from 97 s to 10 s of
  /// CPU at the same error.
  bool class_links = true;
  /// Weight a receiver's link error by sqrt(its area / the mean area of the meshing's patches)
  /// when it is smaller (LinkOptions::receiver_area_m2): subdivided elements and small parts
  /// take coarser links, as their error weighs less in the area-weighted error.
  bool area_weighted_links = false;
  /// Element subdivision weighs an element's jump by sqrt(its area / the mean area of the
  /// meshing's patches) (mark_radiosity_jumps), so that the rounds split where the
  /// area-weighted error is. At equal error against the path tracer: the Cornell box at 1000
  /// patches + 4 rounds 0.0079 in 4.3 s of CPU instead of 7.0 s (refine_jump 0.025 against
  /// 0.05); the classroom at 40k + 2 rounds 0.060 in 48 s instead of 65 s.
  bool area_weighted_marks = true;
  /// Visibility refinement threshold (LinkOptions::visibility_epsilon; 0 = off), relative to
  /// the mean radiosity like refine_epsilon.
  double visibility_epsilon = 0.0;
  /// Rays per element for its open fraction (LinkTransport): cluster irradiance reaches the
  /// parts of a cluster in proportion to the part of their hemisphere that is not covered by a
  /// back side, nor closed by anything within 1e-3 of the scene's diagonal (the meshing's
  /// overlay gap: a frame's rail 1 mm above the niche floor, a book beside another).
  /// 0: uniformly.
  int open_push_rays = 16;
  /// The push's weights at the scale of the cluster pushing (node_open_fractions): a part
  /// whose hemisphere ends within enclosure_scale x that cluster's radius on more than half
  /// its measure gets less of the cluster's light, down to its open part alone where that is
  /// a quarter or less (node_open.hpp): the wall behind a finned radiator, the gaps between
  /// cupboards, the slots between the fins. 0: only back sides and covering gaps close a part
  /// (open_push_rays). The classroom at 40k patches and one round of up to 3 splits: 0.0519
  /// -> 0.0487 against the path tracer at the same time; the Cornell box keeps its figures
  /// (0.0227 and 0.0106 -> 0.0104 at its 500- and 1000-patch settings). A pass whose
  /// iteration diverges with these weights runs again without them
  /// (SolverReport::plain_push_passes).
  double enclosure_scale = 1.0;
  /// Links into unevenly open clusters: a receiver's error estimate in the link oracle is
  /// weighted by 1 + spread_link_factor x its push's unevenness (node_open_spread, in [0, 1]),
  /// so a cluster whose parts are open to different degrees (a floor under a shelf and beside
  /// it, a radiator's fins and the wall behind them) is split until its parts take links of
  /// their own, whose shadow rays see what each part sees, instead of one push by open
  /// fractions from all directions. 0: off (the default). More accuracy per link, not per
  /// second: the classroom at its scene file's thresholds (seeds 1 / 2) 0.0428 / 0.0429 ->
  /// 0.0391 / 0.0402 with 4 (17.6 M -> 21.6 M links, 1.29x the wall time, paired), which
  /// tightened thresholds reach at about the same time (0.0397 at 1 / 1.05 of it). At the
  /// classroom's tightest row it adds to them (0.0363 -> 0.0344). The Cornell box within its
  /// seed noise. A floor under a plate 4 cm above it: its patches' L2 error 0.81 -> 0.46.
  double spread_link_factor = 0.0;
  /// What view shows (the vertex values) from each element's irradiance at its corners
  /// (corner_gather.hpp: its patch-to-patch links' point form factors share its mean among
  /// them) instead of from the element means alone (reconstruct.hpp). The element values do
  /// not change. Measured Cornell box, error of what view shows: 0.0252 -> 0.0161 at 3,000
  /// uniform patches, 0.0142 -> 0.0118 at 500 + 2 rounds, 0.0120 -> 0.0109 at 1,000 + one
  /// round of 3 splits, 0.0102 -> 0.0100 at the example's settings; the classroom 0.0431 ->
  /// 0.0428.
  bool corner_gather = true;
  /// Element subdivision: up to refine_rounds times, after a round's solve, every element
  /// whose radiosity jumps to a neighbour's by more than element_epsilon (radiosity/
  /// element_marks.hpp) is split in four (mesh/refine.hpp), and the solve runs again from the
  /// previous round's radiosity. 0 keeps the meshing's patches as the elements.
  int refine_rounds = 0;
  /// The jump that splits an element, relative to the scene's mean radiosity (the scale of
  /// refine_epsilon too), for an element of the mean patch area (area_weighted_marks). Below
  /// 0 every element is split each round (uniform subdivision).
  double element_epsilon = 0.05;
  /// Also split elements whose own radiosity varies across them by more than the jump
  /// (reflectance x irradiance gradient of their links x diagonal, LinkTransport::
  /// patch_irradiance_gradient): a falloff on a surface too coarse for its neighbours to show.
  bool gradient_marks = true;
  /// Also split elements in a penumbra: those with a partly visible link of their own, by the
  /// irradiance those links would bring unoccluded (LinkTransport::patch_penumbra_irradiance)
  /// times reflectance, against the same jump. A shadow edge inside an element that no
  /// neighbour's value shows yet (the frame's shadow on a window reveal).
  bool penumbra_marks = true;
  /// Link threshold of the rounds before the last, as a multiple of refine_epsilon: they only
  /// decide where to split.
  double round_epsilon_factor = 4.0;
  /// Most splits of one element in one round (mark_radiosity_jumps' max_levels): an element
  /// whose jump is 4^(l-1) times the threshold is split l times at once.
  int split_levels = 1;
  /// The minimum element size min_element_m stands for (m), for a scene of this diagonal (m).
  double min_element_for(double scene_diagonal_m) const {
    return min_element_m > 0.0 ? min_element_m : 1e-3 * scene_diagonal_m;
  }
  /// Elements whose bounding box diagonal is below this (m) are not split; 0: 0.1% of the
  /// scene's bounding-box diagonal (0.94 mm for the Cornell box), where a contact's strip of
  /// straddling elements stops costing accuracy that matters at the benchmark's 1-2% level.
  double min_element_m = 0.0;
  /// No round that could take the mesh past this many elements (each marked element makes at
  /// most 4, its closure bisections aside).
  int max_elements = 1000000;
  /// Shadow rays per link; also the number of stratified point pairs per cluster link.
  int shadow_rays = 4;
  /// More rays for a link whose shadow rays are partly blocked (LinkOptions::penumbra_rays;
  /// bench_accuracy key penumbra_rays).
  int penumbra_rays = 0;
  /// More rays for a leaf link far above the link threshold (LinkOptions::heavy_link_rays;
  /// bench_accuracy key heavy_link_rays). On by default: the classroom gains 0.0007-0.0013
  /// of its view error for 1.02x its wall time; the Cornell box, with no such links to speak
  /// of, is unchanged.
  int heavy_link_rays = 12;
  /// Draw a cluster link's ray ends among the cluster's patches by area times open fraction
  /// (floored at 1 / open_push_rays), not by area alone, each ray weighted back: rays that
  /// would end under a cover (a board behind its papers, a wall behind a shelf) go where the
  /// light lands (LinkOptions::sample_weight; bench key open_sampling). Needs open_push_rays.
  bool open_sampling = true;
  /// Weight a leaf link's shadow rays by their kernels (LinkOptions::kernel_weighted_visibility).
  bool kernel_weighted_visibility = true;
  /// Cosine-distributed rays per patch to measure the power escaping an open scene (and the
  /// power absorbed by back sides of one-sided surfaces).
  int escape_rays = 16;
  /// Called from the calling thread before each subdivision round's links are built, with the
  /// round's element and vertex counts: the io layer's memory guard (it throws to stop).
  std::function<void(int elements, int vertices)> before_round;
  /// Called from the calling thread while links are refined, with the node pairs held so far
  /// (LinkOptions::check_links; each pair makes two links): the memory guard's measured count
  /// (it throws to stop).
  std::function<void(long long pairs)> check_links;
  /// Called from the calling thread with a phase name and the fraction done in [0, 1].
  std::function<void(const char* phase, double fraction)> progress;
};

/// Accepted range of one accuracy setting: the command line and the scene file check the same.
struct SettingRange {
  double min, max;
};
inline constexpr SettingRange link_threshold_range{1e-6, 1.0};
inline constexpr SettingRange refine_rounds_range{0, 8};
inline constexpr SettingRange refine_jump_range{1e-4, 10.0};
inline constexpr SettingRange split_levels_range{1, 4};
inline constexpr SettingRange min_element_range_m{0.0, 1e6};
inline constexpr SettingRange max_elements_range{1, 10000000};

/// options with the scene file's accuracy settings in place of the fields that are not
/// overridden (given on the command line, say): overridden(name) tells, for the names
/// "link_threshold", "emitter_link_threshold", "refine_rounds", "refine_jump", "split_levels",
/// "min_element_m", "max_elements", "area_weighted_links".
SolverOptions with_scene_settings(SolverOptions options, const SceneSolverSettings& scene,
                                  const std::function<bool(const char*)>& overridden);

/// Solve the scene: form factors (hierarchical links with clustering, exact visibility by ray
/// casting), then Jacobi iterations of gathering over the links, then vertex reconstruction.
/// Output is bitwise identical for any thread count with the same seed.
Solution solve_radiosity(Scene scene, const SolverOptions& options);

}  // namespace relrad
