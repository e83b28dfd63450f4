// One gathering sweep over the hierarchical links: pull radiosity up the cluster tree, gather
// irradiance over the links, push it down to the patches.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "radiosity/class_transport.hpp"

namespace relrad {

class ClusterTree;
struct ClusterNode;
struct LinkSet;

/// Applies the link operator H = F B on all bins at once. Flat nodes (one orientation) carry
/// area-averaged radiosity and uniform irradiance. Non-flat nodes carry vectors: the source
/// side W = sum_k B_k A_k n_k radiates W . u / (V . u) toward direction u (V the vector area),
/// the receiver side an irradiance vector I so that patch k receives n_k . I: the push follows
/// each link's direction and conserves the power the link delivers, exactly when all the
/// node's patches face the other end. A per-class node (a few normals: a box, a desk) takes
/// a link with an end not all of whose patches face it per normal class instead
/// (ClassTransport, class_end); other non-flat nodes link only when they face entirely.
/// With gradient_push, a flat node's irradiance reaches its children not uniformly but along
/// the gradient of its links' point-to-point kernels (cos cos / r^2 from the node's centroid
/// to each source's), so a cluster link lights the near side of a large receiver more than
/// the far side; centroids are area-weighted, so the power pushed down is unchanged.
class LinkTransport {
 public:
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// tree and links must outlive this object. width_nm: the bin widths, for the bin-summed
  /// irradiance whose gradient a linear push follows (gradient_push).
  /// open_fraction (per patch, or empty): the part of its hemisphere that does not see the
  /// back of a one-sided surface nor anything within a covering gap (open_fractions); a node's
  /// irradiance then reaches its parts in proportion to it (area-weighted, power kept), so that
  /// a patch covered by a lamp's or a box's back, or by a rail 1 mm above it, gets none of its
  /// cluster's light while its open neighbours get it.
  /// node_open (per node, or empty): the receiving side's weights instead, each node's open
  /// fraction at the scale of its parent (node_open_fractions); the radiating side keeps
  /// open_fraction's. Both conserve the power a link delivers.
  LinkTransport(const ClusterTree& tree, const LinkSet& links, std::span<const float> width_nm,
                bool gradient_push, std::span<const double> open_fraction = {},
                std::span<const double> node_open = {});

  /// b: patches x bins radiosity (W m^-2 nm^-1); h: patches x bins irradiance out (same unit).
  /// Deterministic for any thread count.
  void apply(const RowMatrix& b, RowMatrix& h);

  /// Per patch (patches entries), the magnitude (W m^-3) of the in-plane gradient of its
  /// bin-summed irradiance under radiosity b, as the links reaching it and its flat ancestors
  /// give it: per link, the link's irradiance times kernel_gradient. It sees the smooth falloff
  /// across an element that no neighbour's value shows yet (one element on a block's top), not
  /// shadows, which the jumps between neighbours and patch_penumbra_irradiance find.
  std::vector<double> patch_irradiance_gradient(const RowMatrix& b, int patches) const;

  /// Per patch (patches entries), the irradiance (bin-summed, W m^-2) that its own partly
  /// visible links would bring unoccluded: sum over them of F B_source / (fraction of their
  /// rays unblocked), F with its visibility. A shadow edge crossing an element changes its
  /// irradiance by up to that much across it. Links at its clusters are left out: their
  /// partial visibility says how the cluster's parts differ, not how one element varies.
  std::vector<double> patch_penumbra_irradiance(const RowMatrix& b, int patches) const;

  /// Per link (in LinkSet order), the radiosity (bin-summed, W m^-2) its source shows its
  /// receiver under b in this transport: a flat node's open-weighted mean, a non-flat node's
  /// W . u / (V . u), a class end's classes by their shares; 0 for a link from a single patch,
  /// which has no parts to weight (LinkSet::source_seen -1). Set against source_seen (what the
  /// link's rays saw under the same b) it corrects the link for where in the source the
  /// radiosity lies.
  std::vector<float> shown_radiosity(const RowMatrix& b);

 private:
  void pull(const RowMatrix& b);
  void pull_vector(int n);
  void gather();
  void set_class_factors();
  // The class factors of link l of receiver n (null for an end that is not a class end); at
  // runs over m_factors from class_offsets[n] through n's links and is advanced past l's.
  void class_factors_of(int n, long long l, long long& at, const float*& source_factor,
                        const float*& receiver_factor) const;
  // value = the radiosity source s shows a receiver in direction u (s to it), times f; factor:
  // the link's class factors of a classed s (else null).
  void radiate(int s, const float* factor, const Eigen::Vector3d& u, float f, float* value) const;
  // Receiver n (not flat) takes `value` from direction u into its classes (factor: the link's
  // class factors of a classed n) or its vector.
  void receive(int n, const float* factor, const Eigen::Vector3d& u, const float* value,
               float* const in[3]);
  void push_vector(int n, int child, float* hc);
  void push(RowMatrix& h);
  Eigen::Vector3d kernel_gradient(int receiver, int source) const;
  static Eigen::Vector3d kernel_gradient_at(const Eigen::Vector3d& centroid,
                                            const Eigen::Vector3d& axis, double radius,
                                            const ClusterNode& source);
  void class_gradients(int n, int s, float f, const float* factor);
  Eigen::Vector3d links_gradient(int n, const std::vector<double>& bsum) const;
  std::vector<double> node_bsum(const RowMatrix& b) const;
  double projected(int n, const Eigen::Vector3d& u, bool receiver) const;
  // Row c (0-2) of node n's 3 x bins vector block (non-flat nodes only).
  float* vec(std::vector<float>& v, int n, int c) { return &v[vec_at(n, c)]; }
  const float* vec(const std::vector<float>& v, int n, int c) const { return &v[vec_at(n, c)]; }
  std::size_t vec_at(int n, int c) const {
    return (3 * static_cast<std::size_t>(m_vec[n]) + c) * static_cast<std::size_t>(m_bins);
  }

  const ClusterTree& m_tree;
  const LinkSet& m_links;
  int m_bins;
  std::vector<int> m_vec;  // per node: index into the vector blocks, -1 when flat
  std::optional<ClassTransport> m_classes;
  std::vector<float> m_factors;  // class factors of the links with a per-class end
  // Per link (empty when no link has a class end): which of its ends are class ends.
  static constexpr unsigned char kSourceEnd = 1, kReceiverEnd = 2;
  std::vector<unsigned char> m_class_ends;
  RowMatrix m_node_b, m_node_h;  // nodes x bins: area-averaged radiosity, uniform irradiance
  std::vector<float> m_w, m_i;   // 3 x bins per non-flat node: W (W nm^-1), I (W m^-2 nm^-1)
  // Linear push (flat nodes): per node the bin-summed radiosity (pull, W m^-2) and the
  // gradient in the node's plane of its own links' bin-summed irradiance (gather, W m^-3).
  std::vector<float> m_width;
  bool m_gradient_push;
  std::vector<double> m_node_bsum;
  std::vector<Eigen::Vector3d> m_own_gradient;
  std::vector<double> m_open;  // per node: area mean of the patches' open fractions
  std::vector<Eigen::Vector3d> m_open_vector;  // per node: sum of A_k open_k n_k, m^2
  // The same for the source side (pull, radiate): the patches' own open fractions.
  std::vector<double> m_source_open;
  std::vector<Eigen::Vector3d> m_source_open_vector;
};

}  // namespace relrad
