// How a link with a per-class end (a box's cluster) splits among that end's normal classes:
// from the link's own shadow rays, by the class of the patch each unblocked ray leaves or
// reaches. The shares ride along with the links (LinkSet::class_shares) to the transport.
#pragma once

#include <span>
#include <vector>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/link_oracle.hpp"

namespace relrad {

struct LinkSet;

/// Most floats a pair's shares take: both ends' classes.
constexpr int max_class_share_floats = 2 * ClusterTree::max_normal_classes;

/// The classes of node n a link with node `other` carries (n is a class_end there), else 0.
int end_classes(const ClusterTree& tree, int n, int other);

/// The floats of class shares pair (a, b) carries: a's classes, then b's.
int class_share_count(const ClusterTree& tree, int a, int b);

/// Shares of pair (a, b) from its rays (ignore0 on a's patch, ignore1 on b's; hit: blocked)
/// with weight(r) the r-th ray's transport weight: out gets a's classes' parts of the
/// unblocked weight, then b's, each end's summing to 1 (all 0 when every ray was blocked).
/// An unbiased estimate of each class's part of the link: a box's bottom on the floor gets
/// none of the floor's light, its top the lamp's.
template <class Weight>
void split_by_class(const PatchMesh& mesh, const ClusterTree& tree, int a, int b,
                    std::span<const Ray> rays, std::span<const unsigned char> hit,
                    const Weight& weight, float* out) {
  const int na = end_classes(tree, a, b), nb = end_classes(tree, b, a);
  if (na + nb == 0) return;
  double sum[max_class_share_floats] = {};
  double total = 0.0;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    if (hit[r]) continue;
    const double g = weight(static_cast<int>(r));
    total += g;
    if (na > 0) sum[tree.class_of(a, mesh.normal(rays[r].ignore0))] += g;
    if (nb > 0) sum[na + tree.class_of(b, mesh.normal(rays[r].ignore1))] += g;
  }
  for (int j = 0; j < na + nb; ++j)
    out[j] = total > 0.0 ? static_cast<float>(sum[j] / total) : 0.0f;
}

/// Fills links.class_offsets and links.class_shares, in the links' order, from the pairs'
/// shares in pool. half_of: per link its half-link, 2p (a <- b) or 2p + 1 (b <- a) of pair
/// p (a, b); pair_pool: per pair the place of its shares in pool (-1 for none).
void gather_class_shares(const ClusterTree& tree, const std::vector<long long>& half_of,
                         const std::vector<long long>& pair_pool, const std::vector<float>& pool,
                         LinkSet& links);

}  // namespace relrad
