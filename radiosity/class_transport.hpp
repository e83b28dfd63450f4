// The transport through a cluster of several orientations (a desk, a chair, a box) per normal
// class, so that the cluster can take a link whole whichever way its patches face.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace relrad {

class ClusterTree;
struct ClusterNode;

/// Per normal class of every per-class node (ClusterNode::per_class): the radiosity the
/// class radiates and the irradiance it receives, per bin. A link to or from such a node
/// carries its transport's share per class (LinkSet::class_shares, from the link's own rays):
/// patches facing away from a source, or resting on it (a box's bottom on the floor), get none
/// of its light and show none of their radiosity to a receiver behind them. Like every cluster
/// link it averages the visibility and the kernel over each class of the node. Areas are
/// open-weighted (A_k times the patch's open fraction) when the transport has open fractions,
/// as the vector nodes' are.
class ClassTransport {
 public:
  /// node_open: per node the receiving side's open fraction (LinkTransport's push weights), or
  /// empty (all 1); source_open: the radiating side's (the patches' own), or empty (node_open).
  ClassTransport(const ClusterTree& tree, int bins, std::span<const double> node_open,
                 std::span<const double> source_open = {});

  /// Whether node n is carried per class (ClusterNode::per_class).
  bool holds(int n) const { return m_base[n] >= 0; }
  int classes(int n) const { return m_count[n]; }

  /// A link's factors for node n at one end from its class shares (summing to 1): for n as
  /// the source the weight of W_j in what it radiates (1 / m^2: share_j / A_j), for n as the
  /// receiver the irradiance of class j per unit of the link's (share_j A_n / A_j).
  void source_factors(int n, const float* share, float* factor) const;
  void receiver_factors(int n, const float* share, float* factor) const;

  /// Node n's class sums W_j = sum_k A_k open_k B_k over its patches of class j (W nm^-1),
  /// from its children's (flat children: their area-mean radiosity rows of node_b, which has
  /// `bins` floats per node). Children must have been pulled.
  void pull(int n, const float* node_b);

  /// value = f sum_j factor_j W_j: the radiosity node n shows a link's receiver, times f.
  void radiate(int n, const float* factor, float f, float* value) const;
  /// Clears the irradiance node n's classes gathered.
  void clear(int n);
  /// Node n receives a link's irradiance `value` (W m^-2 nm^-1, its area mean over n): class
  /// j gets factor_j value.
  void receive(int n, const float* factor, const float* value);

  /// Class j (0 <= j < classes(n)) of node n: its unit normal and area-weighted centroid (m).
  const Eigen::Vector3d& normal(int n, int j) const;
  const Eigen::Vector3d& centroid(int n, int j) const { return m_centroid[m_base[n] + j]; }
  /// Adds to class j of node n the in-plane gradient (W m^-3) of the bin-summed irradiance one
  /// of its links brings (gradient push); cleared by clear().
  void add_gradient(int n, int j, const Eigen::Vector3d& gradient) {
    m_own[m_base[n] + j] += gradient;
  }

  /// Pushes node n's class irradiance to its two children: into their classes, or, for a flat
  /// child, into hc[side] (its uniform irradiance) weighted by its open fraction. With
  /// width_nm (the bins' widths; empty: uniformly) a class's irradiance reaches its parts
  /// along its gradient (its links' and what its parent's class passed down), as a flat node's
  /// does: 1 + G . (centroid_part - centroid_class) / T, T its bin sum, clamped at 0 and
  /// rescaled so that the class keeps its power; inherited[side] then gets a flat child's G.
  void push(int n, std::span<const float> width_nm, float* const hc[2],
            Eigen::Vector3d* const inherited[2]);

 private:
  float* w(int j) { return &m_w[static_cast<std::size_t>(j) * m_bins]; }
  float* irr(int j) { return &m_i[static_cast<std::size_t>(j) * m_bins]; }

  const ClusterTree& m_tree;
  int m_bins;
  std::vector<int> m_base;                 // per node: first class index, -1 when not held
  std::vector<int> m_count;                // per node: its classes
  std::vector<int> m_flat_up;              // per flat node: its class in a held parent, or -1
  std::vector<int> m_up;                   // per class of a held node: its parent's class
  std::vector<double> m_area;              // per class: open-weighted area, m^2
  std::vector<double> m_source_area;       // the same with the source side's weights
  std::vector<double> m_area_all;          // per class: area, m^2
  std::vector<Eigen::Vector3d> m_centroid; // per class: area-weighted centroid, m
  std::vector<Eigen::Vector3d> m_own, m_inherited;  // per class: gradients, W m^-3
  std::vector<double> m_open;              // per node: mean open fraction (1 without)
  std::vector<double> m_source_open;       // the same on the source side (pull)
  std::vector<float> m_w, m_i;             // per class x bins: W (W nm^-1), I (W m^-2 nm^-1)
};

}  // namespace relrad
