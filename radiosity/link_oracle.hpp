// The refinement oracle of the hierarchical solve: what to do with one pair of cluster nodes.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "radiosity/cluster_tree.hpp"

namespace relrad {

struct LinkOptions;

/// How the patches of node x face node y: all in front (every patch normal has a positive
/// cosine toward every point of y), all behind, or some of each.
enum class Facing : std::uint8_t { front, back, mixed };

/// Facing of x toward y: for a flat x from the planes' support over both boxes, otherwise from
/// x's normal cone and the cone of directions between the two bounding spheres.
Facing facing(const ClusterNode& x, const ClusterNode& y);

/// Whether a link between nodes x and y carries x's end per normal class (ClassTransport,
/// LinkSet::class_shares): x is per-class and some of its patches do not face y. A node that
/// faces y entirely takes the link through its vector area, which is exact in the cosines.
inline bool class_end(const ClusterNode& x, const ClusterNode& y) {
  return x.per_class() && facing(x, y) != Facing::front;
}

/// Outcome for a node pair: drop (no transport), link, or split node a, node b, or the node
/// itself (a self-pair).
enum class PairAction : std::uint8_t { drop, link, split_a, split_b, split_self };

/// The BF oracle for the pair (a, b), both directions at once (see LinkOptions::epsilon).
/// node_estimate(n): radiosity estimate of node n, W m^-2.
class LinkOracle {
 public:
  LinkOracle(const ClusterTree& tree, const LinkOptions& options);
  PairAction classify(int a, int b) const;
  /// The error estimate of linking a and b (W m^-2, both ways), and how to split the pair.
  double pair_error(int a, int b) const;
  PairAction split_action(int a, int b) const;
  /// Upper bound of the form factor from receiver x to source y, area-averaged over x.
  static double form_factor_bound(const ClusterNode& x, const ClusterNode& y);

 private:
  double estimate(int n) const;
  /// LinkOptions::receiver_area_m2's weight of a receiver's error, in (0, 1].
  double area_weight(const ClusterNode& receiver) const;
  /// LinkOptions::node_spread's weight of a receiver's error, >= 1.
  double spread_weight(int receiver) const;
  /// The pair's error estimate both ways, W m^-2 (see LinkOptions::epsilon).
  double error(const ClusterNode& a, int ia, const ClusterNode& b, int ib, double d) const;
  PairAction split_larger(const ClusterNode& a, const ClusterNode& b) const;

  const ClusterTree& m_tree;
  const LinkOptions& m_opt;
};

}  // namespace relrad
