// The push's weights at the pushing cluster's scale (radiosity/node_open.hpp): light that a
// cluster link brings reaches a part of the cluster only through the part of its hemisphere
// that is open that far, when less than half of it is; and what the solve makes of it, against
// an independent estimate of the direct light.
#include <gtest/gtest.h>

#include <cmath>

#include "mesh/ray_engine.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/exit_rays.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/node_open.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using test::mean_over;
using V = Eigen::Vector3d;

constexpr double kPlateHeight = 0.04;  // m

// A 2 m x 2 m floor (y = 0, facing up) in two surfaces, covered (x < 1) and open (x > 1), and
// a black plate facing down kPlateHeight above the covered half, inside a black box 4 m x 4 m
// x 1 m whose inside emits uniformly (radiance 1 W m^-2 sr^-1 per nm): the floor sees a
// uniform sky, so its direct irradiance is pi x the part of its cosine measure not ending on
// the plate. Surfaces 0 covered, 1 open, 2 plate, 3 sky.
Scene plate_scene(double edge_m) {
  std::vector<Surface> s;
  s.push_back(test::surface(make_rectangle(V(0, 0, 0), V(0, 0, 2), V(1, 0, 0)), 0, edge_m, "covered"));
  s.push_back(test::surface(make_rectangle(V(1, 0, 0), V(0, 0, 2), V(1, 0, 0)), 0, edge_m, "open"));
  s.push_back(test::surface(make_rectangle(V(-0.02, kPlateHeight, -0.02), V(1.02, 0, 0), V(0, 0, 2.04)),
                            1, edge_m, "plate"));
  s.push_back(test::surface(make_box(V(-1, -0.01, -1), V(3, 1, 3), true), 2, 4 * edge_m, "sky"));
  return test::make_scene(std::move(s), {test::material(0.5), test::material(0.0),
                                         test::material(0.0, std::numbers::pi)});
}

// Per node: 0 when its patches all lie under the plate (the covered floor and the plate's
// underside, which faces it 4 cm away), 1 when they all lie on the open floor, else -1.
int side_of(const ClusterTree& tree, const PatchMesh& m, int n) {
  const ClusterNode& node = tree.node(n);
  bool under = true, open = true;
  for (int k = node.first; k < node.first + node.count; ++k) {
    const int s = m.surface(tree.order()[k]);
    under = under && (s == 0 || s == 2);
    open = open && s == 1;
  }
  return under ? 0 : open ? 1 : -1;
}

int parent_of(const ClusterTree& tree, int n) {
  for (int p = 0; p < tree.node_count(); ++p)
    for (int c : tree.node(p).child)
      if (c == n) return p;
  return -1;
}

TEST(NodeOpen, EnclosureWeightIsTheOpenPartBelowAQuarterAndOneFromHalf) {
  EXPECT_EQ(enclosure_weight(0.0), 0.0);
  EXPECT_EQ(enclosure_weight(0.1), 0.1);
  EXPECT_EQ(enclosure_weight(enclosed_below), enclosed_below);
  EXPECT_EQ(enclosure_weight(open_above), 1.0);
  EXPECT_EQ(enclosure_weight(0.8), 1.0);
  EXPECT_NEAR(enclosure_weight(0.375), 0.625, 1e-15);  // linear between: continuous
}

TEST(NodeOpen, ACoveredFloorIsClosedAtItsClustersScaleTheOpenFloorBesideItIsOpen) {
  const Scene scene = plate_scene(0.1);
  const PatchMesh& m = scene.mesh;
  const RayEngine engine(m);
  const RayReach reach = ray_reach(m, engine, 64, 1);
  ASSERT_EQ(reach.per, 64);
  const std::vector<double> none(m.face_count(), 0.0), rho(m.face_count(), 0.5);
  const ClusterTree tree(m, none, rho, true);
  const double covered_m = 0.003;  // below the plate's height: the plate covers nothing
  const std::vector<double> near = open_fractions(reach, covered_m);
  EXPECT_GT(mean_over(m, near, 0), 0.99) << "4 cm is not a covering gap";
  // Scale 0 is the former weight: a leaf's is open_fractions within the covering gap (to
  // rounding: area x open / area).
  const std::vector<double> former = node_open_fractions(tree, reach, covered_m, 0.0);
  for (int n = 0; n < tree.node_count(); ++n) {
    if (tree.node(n).leaf()) {
      EXPECT_DOUBLE_EQ(former[n], near[tree.node(n).patch]) << n;
    }
  }
  // Pushed from clusters 0.5 m in radius or more, what lies under the plate keeps what comes
  // through the 4 cm gap at the plate's edges: a point x from an edge sees out on
  // (1 - x / sqrt(x^2 + h^2)) / 2 of its cosine measure (a long edge), 0.02 at x = 0.1 m. The
  // open floor is open: where it meets the plate's edge less than half of a patch's
  // hemisphere ends on the plate (open_above).
  const std::vector<double> weight = node_open_fractions(tree, reach, covered_m, 1.0);
  int covered = 0, open = 0;
  for (int n = 0; n < tree.node_count(); ++n) {
    const int p = parent_of(tree, n);
    if (p < 0 || tree.node(p).radius < 0.5) continue;
    const int side = side_of(tree, m, n);
    if (side == 0) {
      EXPECT_LT(weight[n], 0.1) << n;
      ++covered;
    } else if (side == 1) {
      EXPECT_DOUBLE_EQ(weight[n], 1.0) << n;
      ++open;
    }
  }
  EXPECT_GT(covered, 0);
  EXPECT_GT(open, 0);
}

// The spread is what tells the link oracle that one push cannot light a node's parts alike.
TEST(NodeOpen, SpreadIsNoneOnTheOpenFloorAndLargeWhereCoveredAndOpenFloorMeet) {
  const Scene scene = plate_scene(0.1);
  const PatchMesh& m = scene.mesh;
  const RayEngine engine(m);
  const RayReach reach = ray_reach(m, engine, 64, 1);
  const std::vector<double> none(m.face_count(), 0.0), rho(m.face_count(), 0.5);
  const ClusterTree tree(m, none, rho, true);
  const double covered_m = 0.003;
  const std::vector<double> spread = node_open_spread(tree, reach, covered_m, 1.0);
  int open = 0, mixed = 0;
  for (int n = 0; n < tree.node_count(); ++n) {
    const ClusterNode& node = tree.node(n);
    EXPECT_GE(spread[n], 0.0) << n;
    EXPECT_LE(spread[n], 1.0) << n;
    if (node.leaf()) {
      EXPECT_EQ(spread[n], 0.0) << "a leaf is one patch: " << n;
      continue;
    }
    // From 0.2 m the open floor's patches weigh 1 and those under the plate's middle next to
    // nothing (a ray must leave the 4 cm gap within 12 degrees of the floor): a node of half
    // each deviates from its mean by about its mean.
    if (node.radius < 0.2) continue;
    const int side = side_of(tree, m, n);
    if (side == 1) {
      EXPECT_LT(spread[n], 1e-12) << n;  // to rounding: the mean of ones is 1 +- 1 ulp
      ++open;
    }
    double covered_area = 0.0, open_area = 0.0;
    for (int k = node.first; k < node.first + node.count; ++k) {
      const int f = tree.order()[k];
      if (m.surface(f) == 0) covered_area += m.area(f);
      if (m.surface(f) == 1) open_area += m.area(f);
    }
    if (side == -1 && std::min(covered_area, open_area) > 0.25 * node.area) {
      EXPECT_GT(spread[n], 0.4) << n;
      ++mixed;
    }
  }
  EXPECT_GT(open, 0);
  EXPECT_GT(mixed, 0);
}

// Independent of the links: the part of a floor point's cosine measure that reaches the sky.
double sky_fraction(const PatchMesh& m, const RayEngine& engine, const V& p, int rays,
                    std::uint64_t stream = 0) {
  int hits = 0;
  for (int k = 0; k < rays; ++k) {
    const double u1 = hash_uniform(7, k, stream, 0), u2 = hash_uniform(7, k, stream, 1);
    const double r = std::sqrt(u1), phi = 2.0 * std::numbers::pi * u2;
    Ray ray;
    ray.origin = (p + V(0, 1e-6, 0)).cast<float>();
    ray.direction = V(r * std::cos(phi), std::sqrt(1.0 - u1), r * std::sin(phi)).cast<float>();
    const Hit hit = engine.closest_hit(ray);
    if (hit.face >= 0 && m.surface(hit.face) == 3) ++hits;
  }
  return static_cast<double>(hits) / rays;
}

// With the floor black to itself (flat), the plate and the sky black, the floor's radiosity is
// 0.5 x its direct irradiance (W m^-2 per nm). A coarse link threshold lets a cluster link from
// the sky reach clusters that hold covered and open floor alike: the weights keep its light off
// the covered part.
TEST(NodeOpen, TheFloorUnderAPlateGetsTheLightItsEdgesLetIn) {
  const Scene scene = plate_scene(0.1);
  const RayEngine engine(scene.mesh);
  // The area mean: one point in each cell of a 40 x 40 grid over the half, at random within
  // it (the covered half's light lies within a few cm of its edges).
  double reference[2] = {0.0, 0.0};
  for (int half = 0; half < 2; ++half) {
    constexpr int n = 40;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x = half + (i + hash_uniform(11, half, i * n + j, 0)) / n;
        const double z = 2.0 * (j + hash_uniform(11, half, i * n + j, 1)) / n;
        reference[half] += 0.5 * std::numbers::pi *
                           sky_fraction(scene.mesh, engine, V(x, 0.0, z), 1024) / (n * n);
      }
  }
  SolverOptions options;
  options.refine_epsilon = 0.2;
  options.spread_link_factor = 0.0;  // the weights alone (the spread: the next test)
  double error[2][2];
  for (int on = 0; on < 2; ++on) {
    options.enclosure_scale = on;
    const Solution s = solve_radiosity(scene, options);
    for (int half = 0; half < 2; ++half) {
      const double mean = test::surface_mean_radiosity(s, half) / 300.0;  // 400-700 nm
      error[on][half] = mean / reference[half] - 1.0;
    }
    EXPECT_EQ(s.report.plain_push_passes, 0);
  }
  // Without the weights the coarse links' light reaches the covered floor as if the plate
  // were not there: 3.2x the reference. With them 1.3x: what is left comes from the
  // isotropic open fraction at each cluster's scale, not from the directions of its links.
  // Bounds: the measured errors (+2.19, +0.31; open -0.097, -0.017) with a margin for the
  // seed; the reference's own spread is about 1% (0.0655-0.0668 W m^-2 per nm for three
  // seeds of its points).
  EXPECT_GT(error[0][0], 1.5) << "the scene does not exercise the weights";
  EXPECT_LT(error[1][0], 0.4);
  EXPECT_LT(std::abs(error[1][1]), 0.03);
  EXPECT_LT(std::abs(error[1][1]), std::abs(error[0][1]));
}

// Per patch of the two floor halves (surfaces 0 and 1), 0.5 x its direct irradiance: the mean
// over 16 points spread over the triangle, each from 1024 cosine rays of its own stream
// (W m^-2 per nm).
std::vector<double> floor_reference(const PatchMesh& m, const RayEngine& engine) {
  std::vector<double> ref(m.face_count(), 0.0);
  for (int f = 0; f < m.face_count(); ++f) {
    if (m.surface(f) > 1) continue;
    const auto t = m.triangle(f);
    for (int k = 0; k < 16; ++k) {
      double u = hash_uniform(13, f, k, 0), v = hash_uniform(13, f, k, 1);
      if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
      const V p = m.point(t[0]) + u * (m.point(t[1]) - m.point(t[0])) +
                  v * (m.point(t[2]) - m.point(t[0]));
      ref[f] += 0.5 * std::numbers::pi * sky_fraction(m, engine, p, 1024, 1 + 16 * f + k) / 16;
    }
  }
  return ref;
}

// A link from the sky to a cluster that holds both covered and open floor is pushed down by
// open fractions, one per patch from all directions; split where those are uneven
// (SolverOptions::spread_link_factor), the covered floor's patches take the sky's light
// through links of their own, whose rays see the gap at the plate's edge or not.
TEST(NodeOpen, SpreadLinksLightTheCoveredFloorPatchByPatch) {
  const Scene scene = plate_scene(0.1);
  const PatchMesh& m = scene.mesh;
  const std::vector<double> ref = floor_reference(m, RayEngine(m));
  double l2[2][2], ratio[2][2];
  for (int on = 0; on < 2; ++on) {
    SolverOptions options;
    options.refine_epsilon = 0.05;
    options.spread_link_factor = on ? 4.0 : 0.0;
    const Solution s = solve_radiosity(scene, options);
    for (int half = 0; half < 2; ++half) {
      double se = 0.0, sr = 0.0, mean = 0.0, mean_ref = 0.0;
      for (int f = 0; f < m.face_count(); ++f) {
        if (m.surface(f) != half) continue;
        const double v = test::band_total(s.scene, s.reflected, f) / 300.0;  // 400-700 nm
        se += m.area(f) * (v - ref[f]) * (v - ref[f]);
        sr += m.area(f) * ref[f] * ref[f];
        mean += m.area(f) * v;
        mean_ref += m.area(f) * ref[f];
      }
      l2[on][half] = std::sqrt(se / sr);
      ratio[on][half] = mean / mean_ref;
    }
  }
  // Measured, seeds 1-4: the covered floor's relative L2 error over its patches 0.80-0.89
  // without, 0.458-0.472 with the spread (mean 1.25-1.31 -> 1.026-1.069 of the reference); the
  // open floor 0.041-0.053 -> 0.032-0.035. Bounds: seed 1 plus 3x the range over the seeds
  // (0.458 + 3 x 0.014, 1.026 + 3 x 0.043). The reference's own noise: about 5% per covered
  // patch (330 escaping rays of 16 x 1024 at a 2% open fraction), 0.06 of the L2 at most.
  EXPECT_GT(l2[0][0], 0.7) << "the scene does not exercise the spread";
  EXPECT_LT(l2[1][0], 0.50);
  EXPECT_LT(std::abs(ratio[1][0] - 1.0), 0.155);
  EXPECT_LT(l2[1][1], l2[0][1]);
}

}  // namespace
}  // namespace relrad
