#include "radiosity/link_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace relrad::link_build {

Ray segment(const Eigen::Vector3d& p, const Eigen::Vector3d& q, int i, int j) {
  Ray r;
  r.origin = p.cast<float>();
  r.direction = (q - p).cast<float>();
  r.t_near = 1e-4f;  // of the segment length: end points sit on the two patches
  r.t_far = 1.0f - 1e-4f;
  r.ignore0 = i;
  r.ignore1 = j;
  return r;
}

Sampler::Sampler(const PatchMesh& mesh, const ClusterTree& tree, const LinkOptions& options)
    : m_mesh(mesh), m_tree(tree), m_opt(options) {
  if (options.sample_weight.empty()) return;
  const std::vector<int>& order = tree.order();
  m_weight_prefix.assign(order.size() + 1, 0.0);
  for (std::size_t k = 0; k < order.size(); ++k)
    m_weight_prefix[k + 1] = m_weight_prefix[k] + mesh.area(order[k]) * options.sample_weight[order[k]];
}

std::pair<int, double> Sampler::sample_end(int n, double u) const {
  if (m_weight_prefix.empty()) return {m_tree.sample_patch(n, u), 1.0};
  const ClusterNode& node = m_tree.node(n);
  const int p = m_tree.sample_patch(n, u, m_weight_prefix);
  const double total = m_weight_prefix[node.first + node.count] - m_weight_prefix[node.first];
  return {p, total / (node.area * m_opt.sample_weight[p])};
}

void Sampler::sample(Candidate& c, Ray* rays, Weights* g, int k_total, int pass) const {
  const ClusterNode& a = m_tree.node(c.a);
  const ClusterNode& b = m_tree.node(c.b);
  k_total = std::max(1, k_total);
  // One mix per number from a per-pair stream key: a pure function of (seed, a, b, k, d).
  std::uint64_t stream = mix64(mix64(mix64(m_opt.seed) ^ c.a) ^ c.b);
  if (pass == 1) stream = mix64(stream ^ 0x70656e756d627261ull);  // "penumbra"
  if (pass == 2) stream = mix64(stream ^ 0x7265647261776e21ull);  // "redrawn!"
  const auto u = [&](int k, int d) {
    return static_cast<double>(mix64(stream ^ (8 * k + d)) >> 11) * 0x1.0p-53;
  };
  const int shift = static_cast<int>(u(k_total, 0) * k_total);
  // Unoccluded geometry: the contour form factor for two patches; for clusters the unbiased
  // point-pair estimate at the shadow rays' end points (a far-field estimate from the vector
  // areas was tried: deterministic, but its O((r/d)^2) bias broke the 0.5 % furnace check).
  double g_all = -1.0;
  if (a.leaf() && b.leaf()) {
    if (pass == 0 || c.unoccluded < 0.0) {
      const bool a_recv = a.area < b.area || (a.area == b.area && a.patch < b.patch);
      const int r = a_recv ? a.patch : b.patch, s = a_recv ? b.patch : a.patch;
      const double f = patch_form_factor_unoccluded(
          m_mesh, r, s, form_factor_quadrature_level(m_mesh, r, s));
      c.unoccluded = f / m_mesh.area(s);
    }
    g_all = c.unoccluded / k_total;
  }
  if (g_all == 0.0) {
    c.count = 0;
    return;
  }
  const double disc_m2 = std::max(a.area, b.area) / k_total;
  int n = 0;
  // A leaf's corners are fetched once for all its rays (a leaf samples only its patch).
  const Corners leaf_a = a.leaf() ? corners(a.patch) : Corners{},
                leaf_b = b.leaf() ? corners(b.patch) : Corners{};
  for (int k = 0; k < k_total; ++k) {
    const int kb = (k + shift) % k_total;
    const auto [i, wi] = a.leaf() ? std::pair{a.patch, 1.0} : sample_end(c.a, (k + u(k, 0)) / k_total);
    const auto [j, wj] = b.leaf() ? std::pair{b.patch, 1.0} : sample_end(c.b, (kb + u(k, 1)) / k_total);
    const Eigen::Vector3d p = a.leaf() ? sample_triangle_stratum(leaf_a[0], leaf_a[1],
                                                                 leaf_a[2], k, u(k, 2), u(k, 3))
                                       : point(i, u(k, 2), u(k, 3));
    const Eigen::Vector3d q = b.leaf() ? sample_triangle_stratum(leaf_b[0], leaf_b[1],
                                                                 leaf_b[2], kb, u(k, 4), u(k, 5))
                                       : point(j, u(k, 4), u(k, 5));
    double gk = g_all;
    const Eigen::Vector3d w = q - p;
    const double d2 = w.squaredNorm();
    const double ci = m_mesh.normal(i).dot(w), cj = -m_mesh.normal(j).dot(w);
    if (gk < 0.0) {
      if (ci <= 0.0 || cj <= 0.0 || d2 <= 0.0) continue;
      // Bounded (cluster_kernel): with 1 / (pi d^2), the classroom's wall and a box file
      // standing 1 mm before it, end points about 10 um apart, made one link's factor 6.6e8
      // and the iteration diverge. Beyond pi d^2 = disc_m2 nothing changes.
      gk = cluster_kernel(ci, cj, d2, disc_m2) * wi * wj / k_total;
    } else if (m_opt.kernel_weighted_visibility) {
      // The ray's point-to-point kernel for now; normalised below.
      gk = ci > 0.0 && cj > 0.0 && d2 > 0.0 ? ci * cj / (d2 * d2) : 0.0;
    }
    rays[n] = segment(p, q, i, j);
    g[n++] = {gk, gk};
  }
  c.count = n;
  // Leaf pairs: the rays' visibility weighted by their kernels, times the exact unoccluded
  // form factor. A plain mean weights the far parts of a large close source like its near
  // parts: a window frame's side 1 mm from a 0.2 m pane element got 0.57-0.81 of its light
  // (the pane's far part is hidden by the next bar, its near part is what lights the side).
  if (g_all >= 0.0 && m_opt.kernel_weighted_visibility) {
    double sum = 0.0;
    for (int r = 0; r < n; ++r) sum += g[r].ab;
    for (int r = 0; r < n; ++r) {
      const double share = sum > 0.0 ? g[r].ab / sum : 1.0 / n;
      g[r] = {g_all * k_total * share, g_all * k_total * share};
    }
  }
}

}  // namespace relrad::link_build
