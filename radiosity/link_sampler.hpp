// The sampling of a node pair's shadow rays and transport weights for the link build
// (hierarchy.cpp). Internal to radiosity/.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <numbers>

#include <Eigen/Core>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/hierarchy.hpp"

namespace relrad::link_build {

// A linked pair waiting for its rays: F_ab = A_b sum_r g_r v_r and F_ba = A_a sum_r g_r v_r
// over its rays [first, first + count), v_r = 1 for an unoccluded ray.
struct Candidate {
  int a, b;
  long long first = 0;
  int count = 0;
  double cached = -1.0;  // the pair's t from LinkOptions::reuse, or -1
  unsigned char cached_visible = 255;  // its LinkSet::visible from the reuse
  // Leaf pairs: the unoccluded form factor over the source's area (m^-2), from the first
  // sampling, for the penumbra's extra rays; -1 for cluster pairs and before sampling.
  double unoccluded = -1.0;
};

// Per ray (or per pair, summed): the transport weights of the two directions, a from b and b
// from a (m^-2).
struct Weights {
  double ab = 0.0, ba = 0.0;
};

/// The key of node pair (a, b) in PairCache and LinkSet order: a in the high 32 bits.
inline std::uint64_t pair_key(int a, int b) {
  return static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32 |
         static_cast<std::uint32_t>(b);
}

/// The point-to-point kernel of a cluster pair's ray, 1 / m^2: cos_i cos_j / max(pi d^2,
/// disc_m2) from ci = n_i . w, cj = -n_j . w, d2 = |w|^2 (w the ray's vector, m). disc_m2, the
/// larger end's area per ray, caps a ray's share of the form factor (source area per ray x
/// kernel) at cos_i cos_j in either direction, what a disc of that area gives at zero distance
/// (Wallace et al. 1989); 1 / (pi d^2) is unbounded where two clusters touch. Farther than
/// sqrt(disc_m2 / pi) it is the unbiased point-pair estimate. 0 where the ray leaves a back side.
inline double cluster_kernel(double ci, double cj, double d2, double disc_m2) {
  if (ci <= 0.0 || cj <= 0.0 || d2 <= 0.0) return 0.0;
  return ci * cj / (d2 * std::max(std::numbers::pi * d2, disc_m2));
}

/// The shadow ray from p to q, points of patches i and j (never hit), t in (1e-4, 1 - 1e-4).
Ray segment(const Eigen::Vector3d& p, const Eigen::Vector3d& q, int i, int j);

/// Samples the shadow rays of a candidate pair: stratified point pairs from a per-pair random
/// stream (deterministic for any thread count), with their transport weights.
class Sampler {
 public:
  Sampler(const PatchMesh& mesh, const ClusterTree& tree, const LinkOptions& options);

  /// k_total rays of pair c into rays[0, k_total) with weights g (m^-2 per ray, see
  /// Candidate, each 1 / k_total of the pair's estimate); c.count = rays written. pass 0 is the
  /// link's first sampling; pass 2 its fresh rays after the visibility test kept it
  /// (redraw_kept); pass 1 its penumbra rays, from another stream, reusing
  /// c.unoccluded.
  void sample(Candidate& c, Ray* rays, Weights* g, int k_total, int pass = 0) const;

 private:
  using Corners = std::array<Eigen::Vector3d, 3>;
  Corners corners(int face) const {
    const auto t = m_mesh.triangle(face);
    return {m_mesh.point(t[0]), m_mesh.point(t[1]), m_mesh.point(t[2])};
  }
  // Uniform point of the patch.
  Eigen::Vector3d point(int face, double u1, double u2) const {
    const Corners v = corners(face);
    return sample_triangle(v[0], v[1], v[2], u1, u2);
  }

  /// A patch of cluster n drawn with density A_p w_p / W_n (LinkOptions::sample_weight; by
  /// area when it is empty), and the factor W_n / (A_n w_p) that keeps a ray's estimate
  /// unbiased.
  std::pair<int, double> sample_end(int n, double u) const;

  const PatchMesh& m_mesh;
  const ClusterTree& m_tree;
  const LinkOptions& m_opt;
  std::vector<double> m_weight_prefix;  // tree order: prefix sums of A_p w_p, m^2
};

}  // namespace relrad::link_build
