// Form factors against Howell's catalogue values (physics.md), through the solver's own
// machinery: the patch-level contour quadrature and the full hierarchical solve.
#include <gtest/gtest.h>

#include <numbers>

#include "mesh/ray_engine.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/link_sampler.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using V = Eigen::Vector3d;

// Surface 0 receives (rho = 1, no emission), surface 1 emits exitance 1 and absorbs everything,
// so the first-bounce reflected radiosity of surface 0 is exactly F_{0->1} per patch.
Scene two_shapes(TriMesh receiver, TriMesh emitter, double edge) {
  std::vector<Surface> s;
  s.push_back(test::surface(std::move(receiver), 0, edge, "receiver"));
  s.push_back(test::surface(std::move(emitter), 1, edge, "emitter"));
  return test::make_scene(std::move(s), {test::material(1.0), test::material(0.0, 1.0)}, 2);
}

// F_{0->1} from the sum over patch pairs of A_i F_ij (unoccluded contour quadrature).
double pairwise(const Scene& scene) {
  const PatchMesh& m = scene.mesh;
  double sum = 0.0, area = 0.0;
  for (int i = 0; i < m.face_count(); ++i) {
    if (m.surface(i) != 0) continue;
    area += m.area(i);
    for (int j = 0; j < m.face_count(); ++j)
      if (m.surface(j) == 1)
        sum += m.area(i) *
               patch_form_factor_unoccluded(m, i, j, form_factor_quadrature_level(m, i, j));
  }
  return sum / area;
}

// F_{0->1} from a full solve: area-weighted mean reflected radiosity of the receiver / 1.
double solved(const Scene& scene) {
  SolverOptions opt;
  opt.escape_rays = 0;
  const Solution s = solve_radiosity(scene, opt);
  double sum = 0.0, area = 0.0;
  for (int i = 0; i < s.scene.mesh.face_count(); ++i)
    if (s.scene.mesh.surface(i) == 0) {
      sum += s.scene.mesh.area(i) * s.reflected(i, 0);
      area += s.scene.mesh.area(i);
    }
  return sum / area;
}

// Tolerance 1 %: the accuracy asked of the form factors by issue 3.
constexpr double kTolerance = 0.01;

TEST(FormFactor, ParallelUnitSquares) {
  const Scene scene = two_shapes(make_rectangle(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)),
                                 make_rectangle(V(0, 0, 1), V(0, 1, 0), V(1, 0, 0)), 0.1);
  EXPECT_NEAR(pairwise(scene), 0.199825, kTolerance * 0.199825);
  EXPECT_NEAR(solved(scene), 0.199825, kTolerance * 0.199825);
}

TEST(FormFactor, PerpendicularSquaresSharingAnEdge) {
  const Scene scene = two_shapes(make_rectangle(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)),
                                 make_rectangle(V(0, 0, 0), V(0, 1, 0), V(0, 0, 1)), 0.1);
  EXPECT_NEAR(pairwise(scene), 0.200044, kTolerance * 0.200044);
  EXPECT_NEAR(solved(scene), 0.200044, kTolerance * 0.200044);
}

TEST(FormFactor, CoaxialDisks) {
  const Scene scene = two_shapes(make_disk(V(0, 0, 0), V(0, 0, 1), 1.0, 0.1),
                                 make_disk(V(0, 0, 1), V(0, 0, -1), 1.0, 0.1), 0.1);
  EXPECT_NEAR(pairwise(scene), 0.381966, kTolerance * 0.381966);
  EXPECT_NEAR(solved(scene), 0.381966, kTolerance * 0.381966);
}

TEST(FormFactor, PointToSmallDistantTriangle) {
  // Far away a triangle acts like a point: F = A cos cos / (pi d^2); the small-solid-angle
  // expansion's error is O((size/d)^2) = 1e-4 here.
  const V p(0, 0, 0), n(0, 0, 1);
  const double h = 0.01, d = 1.0;
  const V a(-h, -h, d), b(h, -h, d), c(0, h, d);  // clockwise seen from p: faces down
  const double area = 0.5 * (b - a).cross(c - a).norm();
  EXPECT_NEAR(point_triangle_form_factor(p, n, a, c, b), area / (std::numbers::pi * d * d),
              1e-3 * area / (std::numbers::pi * d * d));
  EXPECT_EQ(point_triangle_form_factor(p, n, a, b, c), 0.0);  // back side does not emit
}

TEST(FormFactor, Reciprocity) {
  // A_i F_ij = A_j F_ji for every patch pair of the perpendicular squares (the hardest case:
  // adjacent patches at 90 degrees). The quadrature is on the receiver only, so the two sides
  // are independent computations; 1 % of the pair's value, or 1e-6 of A_i for tiny values.
  const Scene scene = two_shapes(make_rectangle(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)),
                                 make_rectangle(V(0, 0, 0), V(0, 1, 0), V(0, 0, 1)), 0.25);
  const PatchMesh& m = scene.mesh;
  const RayEngine engine(m);
  int pairs = 0;
  for (int i = 0; i < m.face_count(); ++i)
    for (int j = 0; j < m.face_count(); ++j) {
      if (m.surface(i) != 0 || m.surface(j) != 1) continue;
      const double fij = m.area(i) * patch_form_factor(m, engine, i, j, 0, 1);
      const double fji = m.area(j) * patch_form_factor(m, engine, j, i, 0, 1);
      EXPECT_NEAR(fij, fji, std::max(0.01 * std::max(fij, fji), 1e-6 * m.area(i)))
          << "pair " << i << ", " << j;
      ++pairs;
    }
  EXPECT_GT(pairs, 10);
}

}  // namespace
}  // namespace relrad

namespace relrad {
namespace {

// A cluster pair's ray kernel (link_sampler.hpp): beyond the disc's radius the point-to-point
// kernel cos cos / (pi d^2) exactly; nearer, a ray's share of the form factor, the source's
// area per ray times the kernel, stays at cos cos (a disc seen from zero distance), so that no
// cluster link's factor exceeds 1 however close two clusters' end points fall.
TEST(ClusterKernel, PointToPointBeyondTheDiscAndBoundedWhereClustersTouch) {
  const double disc_m2 = 0.04 / 4;  // a 0.2 m x 0.2 m cluster end, 4 rays
  const double cos_i = 0.6, cos_j = 0.8;
  for (double d : {10.0, 0.1, 0.0565}) {  // the disc's radius sqrt(0.01 / pi) = 0.0564 m
    const double k = link_build::cluster_kernel(cos_i * d, cos_j * d, d * d, disc_m2);
    EXPECT_DOUBLE_EQ(k, cos_i * cos_j / (std::numbers::pi * d * d)) << d;
  }
  for (double d : {0.05, 1e-3, 1e-5, 1e-8}) {
    const double k = link_build::cluster_kernel(cos_i * d, cos_j * d, d * d, disc_m2);
    EXPECT_DOUBLE_EQ(disc_m2 * k, cos_i * cos_j) << d;
  }
  EXPECT_EQ(link_build::cluster_kernel(-0.1, 0.5, 1.0, disc_m2), 0.0) << "a back side";
}

}  // namespace
}  // namespace relrad
