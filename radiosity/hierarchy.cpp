#include "radiosity/hierarchy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/form_factor.hpp"

namespace relrad {

namespace {

struct Link {
  int source;
  float factor;
};

// A link waiting for its shadow rays: F = unoccluded * visible fraction (leaf source), or
// the sum of per-sample point-pair values g over the unoccluded samples (cluster source).
struct Pending {
  int source;
  bool leaf;
  double value;
  int first_ray, ray_count;
};

struct Scratch {
  std::vector<int> stack;
  std::vector<Pending> pending;
  std::vector<Ray> rays;
  std::vector<double> weight;  // per ray: g for cluster samples, 1 for leaf samples
  std::vector<unsigned char> hit;
};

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

class Gatherer {
 public:
  Gatherer(const PatchMesh& mesh, const ClusterTree& tree, const LinkOptions& options)
      : m_mesh(mesh), m_tree(tree), m_opt(options) {}

  // Refine receiver i against the tree; appends pending links and their rays to s.
  void refine(int i, Scratch& s) const {
    const ClusterNode& ri = m_tree.node(m_tree.leaf_of(i));
    const Eigen::Vector3d& ci = m_mesh.centroid(i);
    const Eigen::Vector3d& ni = m_mesh.normal(i);
    s.stack.assign(1, 0);
    while (!s.stack.empty()) {
      const int n = s.stack.back();
      s.stack.pop_back();
      const ClusterNode& node = m_tree.node(n);
      const Eigen::Vector3d to = node.center - ci;
      // Whole bounding sphere behind the receiver's plane: invisible from every point of i.
      if (ni.dot(to) <= -node.radius) continue;
      if (node.leaf()) {
        if (node.patch != i) leaf_link(i, n, s);
        continue;
      }
      const double d = to.norm();
      if (d < 2.0 * node.radius + ri.radius || !acceptable(ni, to, d, node)) {
        s.stack.push_back(node.child[1]);
        s.stack.push_back(node.child[0]);
        continue;
      }
      cluster_link(i, n, s);
    }
  }

 private:
  // BF criterion: upper estimate of F (cosine at the receiver bounded over the sphere's cone,
  // 1 at the source, nearest distance) times the cluster's radiosity estimate.
  bool acceptable(const Eigen::Vector3d& ni, const Eigen::Vector3d& to, double d,
                  const ClusterNode& node) const {
    const double theta = std::acos(std::clamp(ni.dot(to) / d, -1.0, 1.0));
    const double beta = std::asin(std::min(1.0, node.radius / d));
    const double cos_max = theta <= beta ? 1.0 : std::cos(theta - beta);
    const double gap = d - node.radius;
    const double f_est = node.area * cos_max / (std::numbers::pi * gap * gap);
    return f_est * (node.max_emission + m_opt.b_ambient) <= m_opt.epsilon * m_opt.b_reference;
  }

  void leaf_link(int i, int n, Scratch& s) const {
    const int j = m_tree.node(n).patch;
    if (m_mesh.normal(j).dot(m_mesh.centroid(i) - m_mesh.centroid(j)) <=
        -m_tree.node(m_tree.leaf_of(i)).radius)
      return;  // receiver entirely behind the one-sided source
    const double f =
        patch_form_factor_unoccluded(m_mesh, i, j, form_factor_quadrature_level(m_mesh, i, j));
    if (f <= 0.0) return;
    const auto a = m_mesh.triangle(i), b = m_mesh.triangle(j);
    const int first = static_cast<int>(s.rays.size());
    for (int k = 0; k < m_opt.shadow_rays; ++k) {
      const auto u = [&](int c) { return hash_uniform(m_opt.seed, i, n, 4 * k + c); };
      const Eigen::Vector3d p = sample_triangle_stratum(m_mesh.point(a[0]), m_mesh.point(a[1]),
                                                        m_mesh.point(a[2]), k, u(0), u(1));
      const Eigen::Vector3d q = sample_triangle_stratum(m_mesh.point(b[0]), m_mesh.point(b[1]),
                                                        m_mesh.point(b[2]), k + k / 4, u(2), u(3));
      s.rays.push_back(segment(p, q, i, j));
      s.weight.push_back(1.0);
    }
    s.pending.push_back({n, true, f, first, m_opt.shadow_rays});
  }

  // Stratified area-weighted point pairs: unbiased for the area-averaged form factor including
  // the true orientation of every patch in the cluster.
  void cluster_link(int i, int n, Scratch& s) const {
    const ClusterNode& node = m_tree.node(n);
    const auto a = m_mesh.triangle(i);
    const Eigen::Vector3d& ni = m_mesh.normal(i);
    const int k_total = std::max(1, m_opt.shadow_rays);
    const int first = static_cast<int>(s.rays.size());
    for (int k = 0; k < k_total; ++k) {
      const auto u = [&](int c) { return hash_uniform(m_opt.seed, i, n, 5 * k + c); };
      const int j = m_tree.sample_patch(n, (k + u(4)) / k_total);
      const auto b = m_mesh.triangle(j);
      const Eigen::Vector3d p = sample_triangle_stratum(m_mesh.point(a[0]), m_mesh.point(a[1]),
                                                        m_mesh.point(a[2]), k, u(0), u(1));
      const Eigen::Vector3d q =
          sample_triangle(m_mesh.point(b[0]), m_mesh.point(b[1]), m_mesh.point(b[2]), u(2), u(3));
      const Eigen::Vector3d w = q - p;
      const double d2 = w.squaredNorm();
      const double cos_i = ni.dot(w), cos_j = -m_mesh.normal(j).dot(w);
      if (cos_i <= 0.0 || cos_j <= 0.0) continue;
      const double g = cos_i * cos_j / (d2 * d2 * std::numbers::pi) * node.area / k_total;
      s.rays.push_back(segment(p, q, i, j));
      s.weight.push_back(g);
    }
    const int count = static_cast<int>(s.rays.size()) - first;
    if (count > 0) s.pending.push_back({n, false, 0.0, first, count});
  }

  const PatchMesh& m_mesh;
  const ClusterTree& m_tree;
  const LinkOptions& m_opt;
};

// All links of receiver i, finalised with one batched occlusion query.
long long receiver_links(const Gatherer& gatherer, const RayEngine& engine, int i, Scratch& s,
                         std::vector<Link>& out, long long& leaf_links) {
  s.pending.clear();
  s.rays.clear();
  s.weight.clear();
  gatherer.refine(i, s);
  s.hit.resize(s.rays.size());
  if (!s.rays.empty()) engine.occluded(s.rays, s.hit);
  out.clear();
  out.reserve(s.pending.size());
  for (const Pending& p : s.pending) {
    double visible = 0.0;
    for (int r = p.first_ray; r < p.first_ray + p.ray_count; ++r)
      if (!s.hit[r]) visible += s.weight[r];
    const double f = p.leaf ? p.value * visible / p.ray_count : visible;
    if (f > 0.0) out.push_back({p.source, static_cast<float>(f)});
    leaf_links += p.leaf ? 1 : 0;
  }
  return static_cast<long long>(s.rays.size());
}

}  // namespace

LinkSet build_links(const PatchMesh& mesh, const ClusterTree& tree, const RayEngine& engine,
                    const LinkOptions& options, const std::function<void(double)>& progress) {
  const int n = mesh.face_count();
  const Gatherer gatherer(mesh, tree, options);
  std::vector<std::vector<Link>> per(n);
  std::vector<long long> rays(n, 0), leaves(n, 0);
  // Blocks only pace the progress report; results do not depend on them.
  const int blocks = std::clamp(n / 256, 1, 100);
  for (int b = 0; b < blocks; ++b) {
    const int lo = static_cast<int>(static_cast<long long>(n) * b / blocks);
    const int hi = static_cast<int>(static_cast<long long>(n) * (b + 1) / blocks);
    tbb::parallel_for(tbb::blocked_range<int>(lo, hi, 16), [&](const tbb::blocked_range<int>& r) {
      Scratch scratch;
      for (int i = r.begin(); i != r.end(); ++i)
        rays[i] = receiver_links(gatherer, engine, i, scratch, per[i], leaves[i]);
    });
    if (progress) progress(static_cast<double>(b + 1) / blocks);
  }
  LinkSet links;
  links.offsets.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    links.offsets[i + 1] = links.offsets[i] + static_cast<long long>(per[i].size());
    links.rays += rays[i];
    links.leaf_links += leaves[i];
  }
  links.source.resize(links.offsets[n]);
  links.factor.resize(links.offsets[n]);
  tbb::parallel_for(0, n, [&](int i) {
    long long k = links.offsets[i];
    for (const Link& l : per[i]) {
      links.source[k] = l.source;
      links.factor[k++] = l.factor;
    }
    std::vector<Link>().swap(per[i]);
  });
  return links;
}

}  // namespace relrad
