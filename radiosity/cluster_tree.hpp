// A bounding-volume hierarchy of clusters over the patches: the source side of hierarchical
// radiosity with clustering (Smits, Arvo, Greenberg 1994).
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

namespace relrad {

class PatchMesh;

/// One cluster: the patches order()[first, first + count), bounded by the sphere (center,
/// radius) in m, total area in m^2. Leaves hold exactly one patch; children = -1 there.
struct ClusterNode {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double area = 0.0;
  /// Largest emitted exitance of a patch inside, summed over bins, W m^-2.
  double max_emission = 0.0;
  int first = 0, count = 0;
  int child[2] = {-1, -1};
  int patch = -1;
  bool leaf() const { return child[0] < 0; }
};

/// Binary BVH by median splits along the longest axis of the centroids' bounds. Nodes are stored
/// in depth-first pre-order (parents before children), node 0 is the root. Deterministic.
class ClusterTree {
 public:
  /// emission_w_m2: per patch, emitted exitance summed over bins (W m^-2).
  ClusterTree(const PatchMesh& mesh, std::span<const double> emission_w_m2);

  const std::vector<ClusterNode>& nodes() const { return m_nodes; }
  const ClusterNode& node(int n) const { return m_nodes[n]; }
  int node_count() const { return static_cast<int>(m_nodes.size()); }
  /// Patch indices in tree order: every node's patches are contiguous.
  const std::vector<int>& order() const { return m_order; }
  int leaf_of(int patch) const { return m_leaf[patch]; }
  /// The patch of node n holding area fraction u in [0, 1) of the node, in tree order: area-
  /// weighted sampling, stratified when u is.
  int sample_patch(int n, double u) const;

 private:
  int build(const PatchMesh& mesh, std::span<const double> emission, int first, int count);

  std::vector<ClusterNode> m_nodes;
  std::vector<int> m_order;
  std::vector<int> m_leaf;
  std::vector<double> m_area_prefix;  // m^2, prefix sums of areas in tree order
};

}  // namespace relrad
