#include "radiosity/node_open.hpp"

#include <algorithm>
#include <cmath>

#include "radiosity/cluster_tree.hpp"
#include "radiosity/exit_rays.hpp"

namespace relrad {

double enclosure_weight(double open) {
  if (open <= enclosed_below) return open;
  if (open >= open_above) return 1.0;
  return enclosed_below + (1.0 - enclosed_below) * (open - enclosed_below) / (open_above - enclosed_below);
}

namespace {

std::vector<int> parents(const ClusterTree& tree) {
  std::vector<int> parent(tree.node_count(), -1);
  for (int n = 0; n < tree.node_count(); ++n)
    for (int c : tree.node(n).child)
      if (c >= 0) parent[c] = n;
  return parent;
}

// The weight a push at the scale of node p gives patch i: open(covered_m) x
// enclosure_weight(open(d) / open(covered_m)), d = max(covered_m, scale x p's radius).
double push_weight(const ClusterTree& tree, const RayReach& reach, int i, int p, double covered_m,
                   double scale) {
  const double near = reach.open(i, covered_m);
  const double d = std::max(covered_m, scale * tree.node(p).radius);
  return near * enclosure_weight(near > 0.0 ? reach.open(i, d) / near : 1.0);
}

// sum[n] / the area of node n (0 for an empty node).
void divide_by_area(const ClusterTree& tree, std::vector<double>& sum) {
  for (int n = 0; n < tree.node_count(); ++n)
    sum[n] = tree.node(n).area > 0.0 ? sum[n] / tree.node(n).area : 0.0;
}

}  // namespace

std::vector<double> node_open_fractions(const ClusterTree& tree, const RayReach& reach,
                                        double covered_m, double scale) {
  const std::vector<int> parent = parents(tree);
  // Each patch adds its share to every node on its path to the root: O(patches x depth x
  // log rays), the depth about log2 of the patches (median splits).
  std::vector<double> sum(tree.node_count(), 0.0);
  for (int n = 0; n < tree.node_count(); ++n) {
    const ClusterNode& leaf = tree.node(n);
    if (!leaf.leaf()) continue;
    for (int c = n; c >= 0; c = parent[c]) {
      const int p = parent[c] >= 0 ? parent[c] : c;
      sum[c] += leaf.area * push_weight(tree, reach, leaf.patch, p, covered_m, scale);
    }
  }
  divide_by_area(tree, sum);
  return sum;
}

std::vector<double> node_open_spread(const ClusterTree& tree, const RayReach& reach,
                                     double covered_m, double scale) {
  const std::vector<int> parent = parents(tree);
  // Two walks up from every leaf, as above: the area mean of the leaves' weights at each
  // node's own scale, then their mean absolute deviation from it.
  std::vector<double> mean(tree.node_count(), 0.0), spread(tree.node_count(), 0.0);
  for (int pass = 0; pass < 2; ++pass) {
    for (int n = 0; n < tree.node_count(); ++n) {
      const ClusterNode& leaf = tree.node(n);
      if (!leaf.leaf()) continue;
      for (int c = parent[n]; c >= 0; c = parent[c]) {
        const double w = push_weight(tree, reach, leaf.patch, c, covered_m, scale);
        (pass == 0 ? mean[c] : spread[c]) += leaf.area * (pass == 0 ? w : std::abs(w - mean[c]));
      }
    }
    divide_by_area(tree, pass == 0 ? mean : spread);
  }
  for (int n = 0; n < tree.node_count(); ++n)
    spread[n] = mean[n] > 0.0 ? std::min(1.0, spread[n] / mean[n]) : 0.0;
  return spread;
}

}  // namespace relrad
