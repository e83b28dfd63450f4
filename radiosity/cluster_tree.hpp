// A bounding-volume hierarchy of clusters over the patches: both ends of the links of
// hierarchical radiosity with clustering (Smits, Arvo, Greenberg 1994; Sillion 1995).
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace relrad {

class PatchMesh;

/// One cluster: the patches order()[first, first + count), bounded by the box `box` and the
/// sphere (center, radius) around its centre, in m; total area in m^2. Leaves hold exactly one
/// patch; children = -1 there.
struct ClusterNode {
  Eigen::AlignedBox3d box;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double area = 0.0;
  /// Area-weighted centroid of the patches, m.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  /// Vector area sum_k A_k n_k (m^2): the projected area toward u is vector_area . u whenever
  /// every patch faces u.
  Eigen::Vector3d vector_area = Eigen::Vector3d::Zero();
  /// Normal cone: unit axis and half-angle (rad) holding every patch normal.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double cone = 0.0;
  /// cos and sin of `cone`, for the oracle's angle bounds without inverse trigonometry.
  double cos_cone = 1.0, sin_cone = 0.0;
  /// Every patch has the same normal (cone below 1e-5 rad): one plane, one orientation.
  bool flat = true;
  /// Its patches have at most ClusterTree::max_normal_classes distinct normals (listed by
  /// ClusterTree::normal_classes): a box, a desk or a room of axis-aligned furniture. Such a
  /// node can take a link whatever the facing of its patches: the link's rays then share its
  /// transport among the normal classes (class_shares.hpp, ClassTransport).
  bool classed = true;
  /// Largest emitted exitance of a patch inside, summed over bins, W m^-2.
  double max_emission = 0.0;
  /// Largest reflectance of a patch inside (largest over bins), dimensionless.
  double max_reflectance = 0.0;
  int first = 0, count = 0;
  int child[2] = {-1, -1};
  int patch = -1;
  bool leaf() const { return child[0] < 0; }
  /// Carried per normal class by the transport (ClassTransport): classed and not flat.
  bool per_class() const { return classed && !flat; }
};

/// Binary BVH by median splits along the longest axis of the centroids' bounds, except that a
/// node holding both emitting and non-emitting patches is first split into those two sets (so
/// no cluster link averages a lamp with its dark surroundings). Nodes are stored
/// in depth-first pre-order (parents before children), node 0 is the root. Deterministic.
class ClusterTree {
 public:
  /// Per patch: emitted exitance summed over bins (W m^-2) and largest reflectance over bins.
  /// normal_classes false: no node is classed (every non-flat node links only when it faces
  /// the other end entirely).
  ClusterTree(const PatchMesh& mesh, std::span<const double> emission_w_m2,
              std::span<const double> max_reflectance, bool normal_classes = true);

  const std::vector<ClusterNode>& nodes() const { return m_nodes; }
  const ClusterNode& node(int n) const { return m_nodes[n]; }
  int node_count() const { return static_cast<int>(m_nodes.size()); }
  /// Patch indices in tree order: every node's patches are contiguous.
  const std::vector<int>& order() const { return m_order; }
  int leaf_of(int patch) const { return m_leaf[patch]; }
  /// Most distinct normals a classed node lists.
  static constexpr int max_normal_classes = 16;
  /// The distinct unit normals of node n's patches (angles under 1e-5 rad count as one), in a
  /// deterministic order; empty when the node is not classed. One entry for a flat node.
  std::span<const Eigen::Vector3d> normal_classes(int n) const {
    return {m_class_normals.data() + m_class_offsets[n],
            m_class_normals.data() + m_class_offsets[n + 1]};
  }
  /// The class of classed node n (index into normal_classes(n)) closest to the unit normal v.
  int class_of(int n, const Eigen::Vector3d& v) const;
  /// The patch of node n holding area fraction u in [0, 1) of the node, in tree order: area-
  /// weighted sampling, stratified when u is. prefix (tree order, one more entry than
  /// patches): prefix sums of other per-patch weights to sample by instead of the areas.
  int sample_patch(int n, double u, std::span<const double> prefix = {}) const;

 private:
  int build(const PatchMesh& mesh, std::span<const double> emission,
            std::span<const double> reflectance, int first, int count);

  std::vector<ClusterNode> m_nodes;
  std::vector<int> m_order;
  std::vector<int> m_leaf;
  std::vector<double> m_area_prefix;  // m^2, prefix sums of areas in tree order
  std::vector<int> m_class_offsets;   // nodes + 1 entries into m_class_normals
  std::vector<Eigen::Vector3d> m_class_normals;
  void build_normal_classes(bool enabled);
};

}  // namespace relrad
