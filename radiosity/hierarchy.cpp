#include "radiosity/hierarchy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/link_oracle.hpp"

namespace relrad {

namespace {

using Clock = std::chrono::steady_clock;

struct Pair {
  int a, b;
};

// A linked pair waiting for its rays: F_ab = A_b sum_r g_r v_r and F_ba = A_a sum_r g_r v_r
// over its rays [first, first + count), v_r = 1 for an unoccluded ray.
struct Candidate {
  int a, b;
  long long first = 0;
  int count = 0;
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

/// Breadth-first refinement from the root's self-link; returns the linked pairs in a fixed
/// order (each round's pairs in the order of their parents).
std::vector<Pair> refine_pairs(const ClusterTree& tree, const LinkOracle& oracle) {
  std::vector<Pair> frontier{{0, 0}}, next, linked;
  std::vector<PairAction> action;
  while (!frontier.empty()) {
    action.resize(frontier.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, frontier.size(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k)
                          action[k] = oracle.classify(frontier[k].a, frontier[k].b);
                      });
    next.clear();
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      const Pair p = frontier[k];
      const ClusterNode& a = tree.node(p.a);
      const ClusterNode& b = tree.node(p.b);
      switch (action[k]) {
        case PairAction::drop: break;
        case PairAction::link: linked.push_back(p); break;
        case PairAction::split_a:
          next.push_back({a.child[0], p.b});
          next.push_back({a.child[1], p.b});
          break;
        case PairAction::split_b:
          next.push_back({p.a, b.child[0]});
          next.push_back({p.a, b.child[1]});
          break;
        case PairAction::split_self:
          next.push_back({a.child[0], a.child[0]});
          next.push_back({a.child[1], a.child[1]});
          next.push_back({a.child[0], a.child[1]});
          break;
      }
    }
    frontier.swap(next);
  }
  return linked;
}

class Sampler {
 public:
  Sampler(const PatchMesh& mesh, const ClusterTree& tree, const LinkOptions& options)
      : m_mesh(mesh), m_tree(tree), m_opt(options) {}

  /// Rays of pair c into rays[c.first, c.first + K) with weights g (m^-2 per ray, see
  /// Candidate); c.count = rays written.
  void sample(Candidate& c, Ray* rays, double* g) const {
    const ClusterNode& a = m_tree.node(c.a);
    const ClusterNode& b = m_tree.node(c.b);
    const int k_total = std::max(1, m_opt.shadow_rays);
    const auto u = [&](int k, int d) { return hash_uniform(m_opt.seed, c.a, c.b, 8 * k + d); };
    const int shift = static_cast<int>(u(k_total, 0) * k_total);
    // Unoccluded geometry: the contour form factor for two patches; for clusters the unbiased
    // point-pair estimate at the shadow rays' end points (a far-field estimate from the vector
    // areas was tried: deterministic, but its O((r/d)^2) bias broke the 0.5 % furnace check).
    double g_all = -1.0;
    if (a.leaf() && b.leaf()) {
      const bool a_recv = a.area < b.area || (a.area == b.area && a.patch < b.patch);
      const int r = a_recv ? a.patch : b.patch, s = a_recv ? b.patch : a.patch;
      const double f = patch_form_factor_unoccluded(m_mesh, r, s,
                                                    form_factor_quadrature_level(m_mesh, r, s));
      g_all = f / (m_mesh.area(s) * k_total);
    }
    if (g_all == 0.0) {
      c.count = 0;
      return;
    }
    int n = 0;
    for (int k = 0; k < k_total; ++k) {
      const int kb = (k + shift) % k_total;
      const int i = m_tree.sample_patch(c.a, (k + u(k, 0)) / k_total);
      const int j = m_tree.sample_patch(c.b, (kb + u(k, 1)) / k_total);
      const Eigen::Vector3d p = point(i, a.leaf() ? k : -1, u(k, 2), u(k, 3));
      const Eigen::Vector3d q = point(j, b.leaf() ? kb : -1, u(k, 4), u(k, 5));
      double gk = g_all;
      if (gk < 0.0) {
        const Eigen::Vector3d w = q - p;
        const double d2 = w.squaredNorm();
        const double ci = m_mesh.normal(i).dot(w), cj = -m_mesh.normal(j).dot(w);
        if (ci <= 0.0 || cj <= 0.0 || d2 <= 0.0) continue;
        gk = ci * cj / (std::numbers::pi * d2 * d2 * k_total);
      }
      rays[n] = segment(p, q, i, j);
      g[n++] = gk;
    }
    c.count = n;
  }

 private:
  // Uniform point of the patch; in quarter `stratum` of it when stratum >= 0.
  Eigen::Vector3d point(int face, int stratum, double u1, double u2) const {
    const auto t = m_mesh.triangle(face);
    if (stratum < 0)
      return sample_triangle(m_mesh.point(t[0]), m_mesh.point(t[1]), m_mesh.point(t[2]), u1, u2);
    return sample_triangle_stratum(m_mesh.point(t[0]), m_mesh.point(t[1]), m_mesh.point(t[2]),
                                   stratum, u1, u2);
  }

  const PatchMesh& m_mesh;
  const ClusterTree& m_tree;
  const LinkOptions& m_opt;
};

struct HalfLink {
  int receiver, source;
  float factor;
};

/// Rays for a block of candidates, cast in one parallel batch; appends the two directed links
/// of every pair with a nonzero form factor.
void finish_block(const Sampler& sampler, const RayEngine& engine, const ClusterTree& tree,
                  std::vector<Candidate>& block, int k_total, std::vector<HalfLink>& out,
                  LinkSet& links) {
  const std::size_t n = block.size();
  std::vector<Ray> rays(n * k_total);
  std::vector<double> g(n * k_total);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t c = r.begin(); c != r.end(); ++c)
                        sampler.sample(block[c], &rays[c * k_total], &g[c * k_total]);
                    });
  // Compact to one dense array (fixed order), then cast it in 16-wide packets.
  long long total = 0;
  for (Candidate& c : block) {
    const long long from = static_cast<long long>(&c - block.data()) * k_total;
    c.first = total;
    for (int r = 0; r < c.count; ++r) {
      rays[total + r] = rays[from + r];
      g[total + r] = g[from + r];
    }
    total += c.count;
  }
  std::vector<unsigned char> hit(total);
  const auto t_vis = Clock::now();
  tbb::parallel_for(tbb::blocked_range<long long>(0, total, 1024),
                    [&](const tbb::blocked_range<long long>& r) {
                      engine.occluded(std::span<const Ray>(&rays[r.begin()], r.size()),
                                      std::span<unsigned char>(&hit[r.begin()], r.size()));
                    });
  links.visibility_seconds += std::chrono::duration<double>(Clock::now() - t_vis).count();
  links.rays += total;
  for (const Candidate& c : block) {
    double t = 0.0;
    for (int r = 0; r < c.count; ++r)
      if (!hit[c.first + r]) t += g[c.first + r];
    if (t <= 0.0) continue;
    const ClusterNode& a = tree.node(c.a);
    const ClusterNode& b = tree.node(c.b);
    out.push_back({c.a, c.b, static_cast<float>(b.area * t)});
    out.push_back({c.b, c.a, static_cast<float>(a.area * t)});
    links.leaf_links += a.leaf() && b.leaf() ? 2 : 0;
  }
}

}  // namespace

LinkSet build_links(const PatchMesh& mesh, const ClusterTree& tree, const RayEngine& engine,
                    const LinkOptions& options, const std::function<void(double)>& progress) {
  const auto t0 = Clock::now();
  LinkSet links;
  const int nodes = tree.node_count();
  links.offsets.assign(nodes + 1, 0);
  if (nodes == 0) return links;
  const LinkOracle oracle(tree, options);
  const std::vector<Pair> pairs = refine_pairs(tree, oracle);
  if (progress) progress(0.1);

  const Sampler sampler(mesh, tree, options);
  const int k_total = std::max(1, options.shadow_rays);
  // Blocks bound the ray buffers (about 40 MB) and pace the progress report.
  const std::size_t block_size = std::max<std::size_t>(4096, (1u << 20) / k_total);
  std::vector<HalfLink> half;
  std::vector<Candidate> block;
  for (std::size_t start = 0; start < pairs.size(); start += block_size) {
    const std::size_t end = std::min(pairs.size(), start + block_size);
    block.clear();
    for (std::size_t k = start; k < end; ++k) block.push_back({pairs[k].a, pairs[k].b});
    finish_block(sampler, engine, tree, block, k_total, half, links);
    if (progress) progress(0.1 + 0.9 * static_cast<double>(end) / pairs.size());
  }

  // Group by receiver node: a stable counting sort keeps the deterministic order.
  for (const HalfLink& h : half) ++links.offsets[h.receiver + 1];
  for (int r = 0; r < nodes; ++r) links.offsets[r + 1] += links.offsets[r];
  std::vector<long long> cursor(links.offsets.begin(), links.offsets.end() - 1);
  links.source.resize(half.size());
  links.factor.resize(half.size());
  links.direction.resize(half.size());
  for (const HalfLink& h : half) {
    const long long k = cursor[h.receiver]++;
    links.source[k] = h.source;
    links.factor[k] = h.factor;
    links.direction[k] =
        (tree.node(h.receiver).center - tree.node(h.source).center).normalized().cast<float>();
  }
  links.total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return links;
}

}  // namespace relrad
