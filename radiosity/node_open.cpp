#include "radiosity/node_open.hpp"

#include <algorithm>

#include "radiosity/cluster_tree.hpp"
#include "radiosity/exit_rays.hpp"

namespace relrad {

double enclosure_weight(double open) {
  if (open <= enclosed_below) return open;
  if (open >= open_above) return 1.0;
  return enclosed_below + (1.0 - enclosed_below) * (open - enclosed_below) / (open_above - enclosed_below);
}

std::vector<double> node_open_fractions(const ClusterTree& tree, const RayReach& reach,
                                        double covered_m, double scale) {
  const int nodes = tree.node_count();
  std::vector<int> parent(nodes, -1);
  for (int n = 0; n < nodes; ++n)
    for (int c : tree.node(n).child)
      if (c >= 0) parent[c] = n;
  // Each patch adds its share to every node on its path to the root: O(patches x depth x
  // log rays), the depth about log2 of the patches (median splits).
  std::vector<double> sum(nodes, 0.0);
  for (int n = 0; n < nodes; ++n) {
    const ClusterNode& leaf = tree.node(n);
    if (!leaf.leaf()) continue;
    const double near = reach.open(leaf.patch, covered_m);
    for (int c = n; c >= 0; c = parent[c]) {
      const int p = parent[c] >= 0 ? parent[c] : c;
      const double d = std::max(covered_m, scale * tree.node(p).radius);
      sum[c] += leaf.area * near * enclosure_weight(near > 0.0 ? reach.open(leaf.patch, d) / near : 1.0);
    }
  }
  for (int n = 0; n < nodes; ++n)
    sum[n] = tree.node(n).area > 0.0 ? sum[n] / tree.node(n).area : 0.0;
  return sum;
}

}  // namespace relrad
