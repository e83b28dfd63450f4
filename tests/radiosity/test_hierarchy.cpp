// The link hierarchy's building blocks: the oracle's facing classes and form-factor bound
// (computed from cone sums without inverse trigonometry) against brute force over the patches,
// and the reuse of an earlier build's pairs, which must not change a single link.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "mesh/ray_engine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/hierarchy.hpp"
#include "radiosity/link_oracle.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

// A closed room with an occluding block and a lamp: flat and non-flat clusters, facing, back
// and mixed pairs, and shadows.
Scene room() { return test::closed_lamp_box(0.2, 0.1, 0.15); }

struct Tree {
  explicit Tree(const PatchMesh& mesh)
      : emission(mesh.face_count(), 0.0), rho(mesh.face_count(), 0.7) {
    for (int f = 0; f < mesh.face_count(); ++f)
      if (mesh.material(f) == 1) emission[f] = 20.0;
    tree = std::make_unique<ClusterTree>(mesh, emission, rho);
  }
  std::vector<double> emission, rho;
  std::unique_ptr<ClusterTree> tree;
};

// The patches of node n.
std::vector<int> patches(const ClusterTree& tree, int n) {
  const ClusterNode& node = tree.node(n);
  return {tree.order().begin() + node.first, tree.order().begin() + node.first + node.count};
}

// Signed distances of y's corners from the planes of x's patches, m: the extremes over all
// (patch of x, corner of y).
std::pair<double, double> plane_range(const PatchMesh& mesh, const std::vector<int>& x,
                                      const std::vector<int>& y) {
  double lo = 1e300, hi = -1e300;
  for (int i : x)
    for (int j : y)
      for (int v : mesh.triangle(j)) {
        const double s = mesh.normal(i).dot(mesh.point(v) - mesh.centroid(i));
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
  return {lo, hi};
}

// Deterministic sample of node pairs, every pair of the first levels and strided deeper ones.
std::vector<std::pair<int, int>> node_pairs(const ClusterTree& tree) {
  std::vector<std::pair<int, int>> out;
  const int n = tree.node_count();
  for (int a = 1; a < n; a += 7)
    for (int b = a + 1; b < n; b += 13) out.push_back({a, b});
  return out;
}

TEST(LinkOracle, FacingAgreesWithEveryPatchPlane) {
  const Scene scene = room();
  const PatchMesh& mesh = scene.mesh;
  const Tree t(mesh);
  int front = 0, back = 0;
  for (const auto& [a, b] : node_pairs(*t.tree)) {
    const ClusterNode& x = t.tree->node(a);
    const ClusterNode& y = t.tree->node(b);
    const Facing f = facing(x, y);
    if (f == Facing::mixed) continue;
    const auto [lo, hi] = plane_range(mesh, patches(*t.tree, a), patches(*t.tree, b));
    // 1e-9 of the room size: corners on a patch's own plane (shared edges) sit at 0.
    const double tol = 1e-9;
    if (f == Facing::front) {
      ++front;
      EXPECT_GE(lo, -tol) << a << " " << b;
    } else {
      ++back;
      EXPECT_LE(hi, tol) << a << " " << b;
    }
  }
  EXPECT_GT(front, 100);  // the check saw both classes
  EXPECT_GT(back, 100);
}

TEST(LinkOracle, FormFactorBoundHoldsForSeparatedNodes) {
  const Scene scene = room();
  const PatchMesh& mesh = scene.mesh;
  const Tree t(mesh);
  int checked = 0;
  for (const auto& [a, b] : node_pairs(*t.tree)) {
    const ClusterNode& x = t.tree->node(a);
    const ClusterNode& y = t.tree->node(b);
    if ((x.center - y.center).norm() <= x.radius + y.radius) continue;
    if (x.count * y.count > 400) continue;  // keep the brute force small
    // Unoccluded form factor from x to y, area-averaged over x: sum_i A_i sum_j F_ij / A_x,
    // each F_ij from the contour quadrature (about 1 % accurate, far below the bound's slack
    // for clusters; for two leaves the bound is checked with that 1 % margin).
    double f = 0.0;
    for (int i : patches(*t.tree, a))
      for (int j : patches(*t.tree, b))
        f += mesh.area(i) *
             patch_form_factor_unoccluded(mesh, i, j, form_factor_quadrature_level(mesh, i, j));
    f /= x.area;
    EXPECT_LE(f, 1.01 * LinkOracle::form_factor_bound(x, y) + 1e-12) << a << " " << b;
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

/// The room with its cluster tree and ray engine, for building its links.
struct RoomLinks {
  Scene scene = room();
  const PatchMesh& mesh = scene.mesh;
  Tree t{mesh};
  RayEngine engine{mesh};
};

/// The room's link options at threshold epsilon: radiosity scale 10 W m^-2, ambient 7.
LinkOptions room_links(double epsilon) {
  LinkOptions options;
  options.epsilon = epsilon;
  options.b_reference = 10.0;
  options.b_ambient = 7.0;
  return options;
}

// Pairs of a coarse build reused by a finer one: the links must be bitwise those of a fresh
// build, with fewer rays cast.
TEST(Hierarchy, ReusedPairsGiveIdenticalLinks) {
  const RoomLinks r;
  LinkOptions coarse = room_links(0.08);
  coarse.keep_pairs = true;
  const LinkSet first = build_links(r.mesh, *r.t.tree, r.engine, coarse, {});
  ASSERT_FALSE(first.pairs.entries.empty());
  LinkOptions fine = coarse;
  fine.epsilon = 0.005;
  fine.keep_pairs = false;
  const LinkSet fresh = build_links(r.mesh, *r.t.tree, r.engine, fine, {});
  fine.reuse = &first.pairs;
  const LinkSet reused = build_links(r.mesh, *r.t.tree, r.engine, fine, {});
  EXPECT_GT(reused.reused_pairs, 0);
  EXPECT_LT(reused.rays, fresh.rays);
  EXPECT_EQ(reused.offsets, fresh.offsets);
  EXPECT_EQ(reused.source, fresh.source);
  EXPECT_EQ(reused.factor, fresh.factor);
  EXPECT_EQ(reused.leaf_links, fresh.leaf_links);
  // A different seed draws other rays: the cache would be wrong and must not be offered then;
  // check that the values do depend on the seed, so the test above is not vacuous.
  LinkOptions other = fine;
  other.reuse = nullptr;
  other.seed = 7;
  EXPECT_NE(build_links(r.mesh, *r.t.tree, r.engine, other, {}).factor, fresh.factor);
}

// The memory guard's hook: the refinement reports the pairs it holds as it grows, the last
// report bounds the links made, and a guard that throws stops the build there.
TEST(Hierarchy, LinkCheckSeesTheGrowingPairCountAndCanStopIt) {
  const RoomLinks r;
  LinkOptions options = room_links(0.005);
  std::vector<long long> seen;
  options.check_links = [&seen](long long pairs) { seen.push_back(pairs); };
  const LinkSet links = build_links(r.mesh, *r.t.tree, r.engine, options, {});
  ASSERT_GE(seen.size(), 3u);
  // The last report, with nothing left to refine, is the linked pairs: each makes at most two
  // links (one per direction; a fully hidden one none).
  EXPECT_GT(links.size(), 0);
  EXPECT_LE(links.size(), 2 * seen.back());
  EXPECT_GE(links.size(), seen.back()) << "most pairs see each other";
  EXPECT_GT(seen.back(), seen.front());
  struct Stop {};
  const long long limit = seen.back() / 2;
  options.check_links = [limit](long long pairs) {
    if (pairs > limit) throw Stop{};
  };
  EXPECT_THROW(build_links(r.mesh, *r.t.tree, r.engine, options, {}), Stop);
}

/// Two builds' links over seeds 1..seeds, per link of `take` (receiver, source; a link that a
/// seed's rays all blocked counts 0): the summed variances over seeds of each build's factors,
/// and the difference of their summed means (b - a).
struct SeedComparison {
  std::size_t links = 0;
  double var_a = 0.0, var_b = 0.0, diff = 0.0;
  int seeds = 0;
  /// 4 standard errors of diff, the links' noise taken as independent.
  double four_se() const { return 4.0 * std::sqrt((var_a + var_b) / seeds); }
};
template <typename Take>
SeedComparison compare_over_seeds(const RoomLinks& r, LinkOptions a, LinkOptions b, int seeds,
                                  Take take) {
  const auto factors = [&](const LinkSet& links) {
    std::map<std::pair<int, int>, double> out;
    for (int n = 0; n < r.t.tree->node_count(); ++n)
      for (long long k = links.offsets[n]; k < links.offsets[n + 1]; ++k)
        if (take(n, links.source[k])) out[{n, links.source[k]}] = links.factor[k];
    return out;
  };
  std::map<std::pair<int, int>, std::array<double, 4>> stats;  // sum and sum of squares, both
  for (int seed = 1; seed <= seeds; ++seed) {
    a.seed = b.seed = static_cast<std::uint64_t>(seed);
    for (const auto& [key, f] : factors(build_links(r.mesh, *r.t.tree, r.engine, a, {})))
      (stats[key][0] += f, stats[key][1] += f * f);
    for (const auto& [key, f] : factors(build_links(r.mesh, *r.t.tree, r.engine, b, {})))
      (stats[key][2] += f, stats[key][3] += f * f);
  }
  SeedComparison out;
  out.links = stats.size();
  out.seeds = seeds;
  for (const auto& [key, s] : stats) {
    const double ma = s[0] / seeds, mb = s[2] / seeds;
    out.var_a += s[1] / seeds - ma * ma;
    out.var_b += s[3] / seeds - mb * mb;
    out.diff += mb - ma;
  }
  return out;
}

// Heavy links' extra rays (LinkOptions::heavy_link_rays), chosen by the oracle's estimate: each
// heavy leaf link keeps its mean over seeds and loses most of its variance.
TEST(Hierarchy, HeavyLinkRaysKeepEachLinksMeanAndCutItsNoise) {
  const RoomLinks r;
  LinkOptions plain = room_links(0.005);
  plain.heavy_link_factor = 1.0;  // the small room has few links 16x above its threshold
  plain.heavy_link_rays = 0;
  LinkOptions heavy = plain;
  heavy.heavy_link_rays = 28;
  const LinkOracle oracle(*r.t.tree, plain);
  const double limit = plain.heavy_link_factor * plain.epsilon * plain.b_reference;
  const SeedComparison c = compare_over_seeds(r, plain, heavy, 32, [&](int n, int s) {
    return r.t.tree->node(n).leaf() && r.t.tree->node(s).leaf() && oracle.pair_error(n, s) > limit;
  });
  ASSERT_GT(c.links, 50u);
  ASSERT_GT(c.var_a, 0.0) << "no heavy link has noisy rays: the test would be vacuous";
  // 4 + 28 rays against 4: about 1/8 of the variance where the rays decide it (measured: 47,498
  // links, 0.00154 -> 0.000274); 0.5 leaves room for links the rays barely change.
  EXPECT_LT(c.var_b, 0.5 * c.var_a);
  // Unbiased: the summed means agree within 4 standard errors of their difference (measured
  // 0.017 of 292, the standard error 0.0075).
  EXPECT_LT(std::abs(c.diff), c.four_se());
}

// Cluster links' ray ends drawn by weight (LinkOptions::sample_weight, here arbitrary in [0.05,
// 1.05]) and weighted back: each link with a cluster at either end keeps its mean over seeds.
TEST(Hierarchy, WeightedClusterEndsKeepEachLinksMean) {
  const RoomLinks r;
  std::vector<double> weight(r.mesh.face_count());
  for (int f = 0; f < r.mesh.face_count(); ++f) weight[f] = 0.05 + hash_uniform(5, f, 0, 0);
  const LinkOptions area = room_links(0.005);
  LinkOptions weighted = area;
  weighted.sample_weight = weight;
  const SeedComparison c = compare_over_seeds(r, area, weighted, 32, [&](int n, int s) {
    return !(r.t.tree->node(n).leaf() && r.t.tree->node(s).leaf());
  });
  ASSERT_GT(c.links, 50u);
  // Unbiased: the summed means agree within 4 standard errors of their difference (measured:
  // 3,196 links summing to 3.98, 0.0034 apart, 4 standard errors 0.021; without the weights
  // multiplied back they were 0.0143 apart, with 4 standard errors 0.0132).
  EXPECT_LT(std::abs(c.diff), c.four_se());
  // Not vacuous: the weights move the rays (these arbitrary ones, uncorrelated with what the
  // rays see, raise the variance 0.00017 -> 0.00070).
  EXPECT_NE(c.var_a, c.var_b);
}
}  // namespace
}  // namespace relrad
