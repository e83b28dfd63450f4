// Link refinement for two-sided hierarchical radiosity with clustering (Hanrahan, Salzman,
// Aupperle 1991; Smits, Arvo, Greenberg 1994; Sillion 1995): links between arbitrary node
// pairs of the cluster tree, refined from the root's self-link by a BF oracle.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace relrad {

class PatchMesh;
class RayEngine;
class ClusterTree;

/// The linked node pairs of a build with their visibility-weighted transport sums (Candidate
/// in hierarchy.cpp: F_ab = A_b t, F_ba = A_a t), sorted by key = a << 32 | b. A pair's value
/// is a pure function of (seed, a, b, shadow_rays), so a later build with the same seed and
/// ray count reuses it instead of casting its rays again: the result is bitwise the same.
struct PairCache {
  struct Entry {
    std::uint64_t key;
    double value;             // the pair's transport sum; -1: unknown (split for visibility)
    unsigned char visible;    // LinkSet::visible of its links
  };
  std::vector<Entry> entries;
  /// The cached entry of pair (a, b), or null when the pair is not in the cache.
  const Entry* find(int a, int b) const;
};

/// Refinement settings. Radiosities are scalars summed over bins, W m^-2.
struct LinkOptions {
  /// BF oracle: a node pair is linked when, both ways, (upper bound of the form factor) x
  /// (source radiosity estimate) x (largest receiver reflectance) [x variation, below]
  /// <= epsilon * b_reference; otherwise the larger node is split.
  double epsilon = 0.01;
  /// Links whose source holds an emitter weigh their error this many times (>= 1): direct
  /// light carries the sharp shadows and falloffs that a coarse link smears, and its error is
  /// not averaged away by further bounces (SolverOptions::emitter_epsilon).
  double emitter_factor = 1.0;
  /// Weight the transport by the relative variation of the kernel over the pair,
  /// min(1, 2 (r_a + r_b) / d): an estimate of the link's error rather than its size. Off: on
  /// the Cornell box it gives fewer links but a larger error per link than a smaller epsilon
  /// without it (bench_solve accuracy measure).
  bool variation_weighted = false;
  /// Mean radiosity of the scene, W m^-2 (the scale the error is relative to).
  double b_reference = 1.0;
  /// Receiver area scale (m^2; 0: off): a receiver smaller than this takes its light through
  /// coarser links, its error estimate weighted by sqrt(area / receiver_area_m2) (at most 1):
  /// what its error adds to an area-weighted L2 error. Subdivided elements and small parts then
  /// no longer take as many links as a patch of the mean size.
  double receiver_area_m2 = 0.0;
  /// First pass: a node's radiosity estimate is its largest emission plus b_ambient (W m^-2).
  double b_ambient = 0.0;
  /// BF re-refinement: per node, the largest radiosity of a patch inside from an earlier solve
  /// (W m^-2); replaces the first-pass estimate when not empty.
  std::span<const double> node_radiosity;
  /// Radiosity weighting of cluster links: per patch its radiosity from an earlier solve
  /// (W m^-2, summed over bins), or empty. A link from a cluster then also records the
  /// radiosity its unblocked rays saw at their source ends (LinkSet::source_seen), weighted
  /// as the rays weigh in its form factor, for LinkTransport::shown_radiosity to set against.
  std::span<const double> patch_radiosity;
  /// Per node, its push's unevenness (node_open_spread), or empty: a receiver's error estimate
  /// is weighted by 1 + spread_factor x that, so enclosed parts get links of their own.
  std::span<const double> node_spread;
  double spread_factor = 0.0;
  /// Per patch, a weight (> 0) by which, times its area, a cluster link's ray ends are drawn
  /// among the cluster's patches, each ray's weight multiplied back by the cluster's mean
  /// weight over the patch's (unbiased for any positive weights); empty: by area alone.
  std::span<const double> sample_weight;
  /// Shadow rays per link (stratified point pairs between the two nodes).
  int shadow_rays = 4;
  /// Rays added to a link whose shadow rays are partly blocked (a penumbra): its visibility is
  /// then estimated from shadow_rays + penumbra_rays rays. Small elements in a penumbra each
  /// carry their own 4-ray estimate (up to 25% noise at half visibility), which shows as
  /// mottling once elements are a few pixels wide. 0: off (the default: on the Cornell box 12
  /// more rays moved the view error by -0.001 to +0.0006 at 15% more CPU, within seed noise).
  int penumbra_rays = 0;
  /// Rays added to a leaf link whose error estimate exceeds heavy_link_factor x the link
  /// threshold (epsilon * b_reference): the oracle would split it many times over, but both
  /// ends are elements, so it carries one of the largest transports and its shadow rays' noise
  /// is not averaged away by other links (a window frame's side a millimetre from the pane).
  /// Chosen by the oracle's estimate, never by the first rays' outcome, so the mean over all
  /// rays stays unbiased (penumbra_rays chooses by the outcome). 0: off.
  int heavy_link_rays = 0;
  /// The classroom (scene settings, 12 rays, seeds 1 / 2): 16 gives 0.0421 / 0.0416 against
  /// 0.0428 / 0.0429 without, with 8% of the candidates heavy (21 M rays more than the 65 M);
  /// at 1 about the same error at 1.18x the wall (paired).
  double heavy_link_factor = 16.0;
  /// Leaf pairs: each shadow ray's visibility weighted by its point-to-point kernel
  /// (cos cos / r^2) rather than equally, times the exact unoccluded form factor.
  bool kernel_weighted_visibility = true;
  std::uint64_t seed = 1;
  /// Pairs of an earlier build with the same seed and shadow_rays (or null): reused.
  const PairCache* reuse = nullptr;
  /// Fill LinkSet::pairs (for a later build): 24 bytes per linked pair.
  bool keep_pairs = false;
  /// Visibility refinement: a cluster pair whose shadow rays are partly blocked and whose
  /// error estimate exceeds visibility_epsilon * b_reference is split instead of linked (its
  /// averaged visibility would light the hidden parts of a node with the visible parts'
  /// light), up to visibility_rounds times. 0: off.
  double visibility_epsilon = 0.0;
  int visibility_rounds = 3;
  /// Called from the calling thread as the pair refinement grows (refine_pairs' check), with
  /// the pairs held so far: the io layer's memory guard, which throws to stop.
  std::function<void(long long pairs)> check_links;
};

/// All links, grouped by receiver node: links of node r are [offsets[r], offsets[r+1]).
/// factor[k] is the form factor from receiver r to source[k], area-averaged over r, visibility
/// included (dimensionless); direction[k] the unit vector from the source's to the receiver's
/// centre, which orients the push of a non-flat receiver and the radiation of a non-flat source.
struct LinkSet {
  std::vector<long long> offsets;
  std::vector<int> source;
  std::vector<float> factor;
  std::vector<Eigen::Vector3f> direction;
  /// Per-class ends (class_end in link_oracle.hpp): per link, in each receiver's link order,
  /// the source's class shares when it is a class end, then the receiver's: the parts of
  /// the link's transport that leave or reach each of the node's normal classes (summing to 1
  /// per end), from the link's own unblocked shadow rays. Receiver n's links' shares start at
  /// class_offsets[n].
  std::vector<long long> class_offsets;
  /// Per link: the fraction of its first shadow_rays rays that were unblocked, x 255 (255:
  /// all). A partly visible link of a leaf marks a penumbra on its receiver
  /// (LinkTransport::patch_penumbra_irradiance).
  std::vector<unsigned char> visible;
  std::vector<float> class_shares;
  /// With LinkOptions::patch_radiosity, per link whose source is a cluster: the earlier
  /// radiosity (bin-summed, W m^-2) at the source ends of its unblocked shadow rays, each
  /// weighted as in its form factor: the radiosity the source sends this receiver as the rays
  /// see it, where its bright parts lie. -1 for a patch source; empty without the weighting.
  std::vector<float> source_seen;
  long long rays = 0;
  long long leaf_links = 0;
  /// Node pairs linked by this build that took their value from LinkOptions::reuse.
  long long reused_pairs = 0;
  /// Cluster pairs split for their partial visibility (LinkOptions::visibility_epsilon).
  long long visibility_splits = 0;
  /// With LinkOptions::keep_pairs: every linked pair of this build with its value, for a
  /// later build's LinkOptions::reuse.
  PairCache pairs;
  /// Wall time of the ray casting alone and of the whole link construction, s.
  double visibility_seconds = 0.0, total_seconds = 0.0;
  long long size() const { return static_cast<long long>(source.size()); }
};

/// Per patch, the links it gathers over: those received at its leaf and at every ancestor.
std::vector<long long> links_per_patch(const ClusterTree& tree, const LinkSet& links);

/// Refine links over all node pairs starting at the root's self-link; cast every link's shadow
/// rays in large batches. Random numbers come from (seed, node pair, sample), every parallel
/// step writes fixed slots, so the result is identical for any number of TBB threads.
/// progress(fraction) is called from this thread.
LinkSet build_links(const PatchMesh& mesh, const ClusterTree& tree, const RayEngine& engine,
                    const LinkOptions& options, const std::function<void(double)>& progress);

}  // namespace relrad
