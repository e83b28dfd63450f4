// Links from emitters at their own threshold (SolverOptions::emitter_epsilon): a lamp's
// penumbra on a floor, behind the edge of a black plate, against the closed form of a point's
// form factor to the lamp's visible rectangle (no code shared with the solver).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "closed_forms.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using V = Eigen::Vector3d;

constexpr double kLampHeight = 1.0, kPlateHeight = 0.5, kPlateEdgeX = 0.5;
constexpr double kLamp0 = 0.4, kLamp1 = 0.6;  // the lamp's square, x and y, m
constexpr double kFloorRho = 0.5;

// The floor point's form factor to the part of the lamp it sees past the plate (which covers
// x >= kPlateEdgeX at kPlateHeight): a lamp point q is hidden when the segment crosses the
// plate's height at x >= the edge, i.e. q.x >= px + (edge - px) h_lamp / h_plate.
double visible_lamp_factor(double px, double py) {
  const double cut = px + (kPlateEdgeX - px) * kLampHeight / kPlateHeight;
  const double x1 = std::min(kLamp1, cut);
  return x1 > kLamp0 ? test::rectangle_form_factor(px, py, kLampHeight, kLamp0, x1, kLamp0, kLamp1)
                     : 0.0;
}

Scene penumbra_scene() {
  std::vector<Surface> s;
  s.push_back(test::surface(make_rectangle(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)), 0, 0.04,
                            "floor"));
  s.push_back(test::surface(make_rectangle(V(kLamp0, kLamp0, kLampHeight), V(0, kLamp1 - kLamp0, 0),
                                           V(kLamp1 - kLamp0, 0, 0)),
                            1, 0.05, "lamp"));
  // Black plate facing the floor, well past the lamp's shadow on every side but its edge.
  s.push_back(test::surface(make_rectangle(V(kPlateEdgeX, -1, kPlateHeight), V(0, 3, 0),
                                           V(1.5, 0, 0)),
                            2, 0.25, "plate"));
  return test::make_scene(std::move(s), {test::material(kFloorRho), test::material(0.0, 20.0),
                                         test::material(0.0)});
}

// Relative area-weighted L2 error of the floor's element radiosities against rho x the lamp's
// exitance x the closed-form factor averaged over each element (a 6 x 6 grid of barycentric
// points per triangle).
double floor_error(const Solution& sol) {
  const PatchMesh& m = sol.scene.mesh;
  const double exitance = test::surface_exitance(sol, 1);  // the lamp's
  double num = 0.0, den = 0.0;
  constexpr int k = 6;
  for (int f = 0; f < m.face_count(); ++f) {
    if (m.surface(f) != 0) continue;
    const auto t = m.triangle(f);
    const V a = m.point(t[0]), b = m.point(t[1]), c = m.point(t[2]);
    double mean = 0.0;
    int n = 0;
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j, ++n) {
        const double u = (i + 1.0 / 3.0) / k, v = (j + 1.0 / 3.0) / k;
        const V p = a + u * (b - a) + v * (c - a);
        mean += visible_lamp_factor(p.x(), p.y());
      }
    const double exact = kFloorRho * exitance * mean / n;
    const double got = test::band_total(sol.scene, sol.reflected, f);
    num += m.area(f) * (got - exact) * (got - exact);
    den += m.area(f) * exact * exact;
  }
  return std::sqrt(num / den);
}

TEST(EmitterLinks, FactorIsTheRatioOfTheThresholdsAndNeverCoarsens) {
  SolverOptions o;
  o.refine_epsilon = 0.02;
  EXPECT_EQ(o.emitter_factor(), 1.0);  // 0: the link threshold
  o.emitter_epsilon = 0.005;
  EXPECT_DOUBLE_EQ(o.emitter_factor(), 4.0);
  o.emitter_epsilon = 0.05;  // coarser than the threshold: ignored
  EXPECT_EQ(o.emitter_factor(), 1.0);
}

// The check of the closed form itself: the unoccluded lamp from under its centre, and the
// penumbra's ends (the plate's edge line x = 0.4 sees all of it, x = 0.6 nothing).
TEST(EmitterLinks, TheClosedFormSeesTheWholeLampOrNoneAtThePenumbrasEnds) {
  const double h = kLampHeight, half = 0.1;
  // A centred square of side 2 half: four corner rectangles.
  EXPECT_NEAR(test::rectangle_form_factor(0.5, 0.5, h, 0.4, 0.6, 0.4, 0.6),
              4.0 * test::corner_form_factor(half, half, h), 1e-15);
  EXPECT_NEAR(visible_lamp_factor(0.4, 0.5), test::rectangle_form_factor(0.4, 0.5, h, 0.4, 0.6, 0.4, 0.6),
              1e-15);
  EXPECT_EQ(visible_lamp_factor(0.6, 0.5), 0.0);
  // A small square far below: F -> A cos^2 / (pi r^2).
  EXPECT_NEAR(test::rectangle_form_factor(0.5, 0.5, 10.0, 0.49, 0.51, 0.49, 0.51),
              4e-4 / (std::numbers::pi * 100.0), 1e-9);
}

// At a coarse link threshold the floor takes the lamp through cluster links, which spread the
// penumbra over their parts; the emitter threshold links the floor's elements to the lamp one
// by one. Measured over seeds 1-3: 0.042-0.043 with 10.4k links at the coarse threshold alone,
// 0.0095-0.0100 with 44.6k links with the emitter threshold (what 4 kernel-weighted shadow
// rays per link leave in the penumbra); the bounds are half the first and twice the second.
TEST(EmitterLinks, ALampsPenumbraComesToTheClosedFormWithTheEmitterThreshold) {
  const Scene scene = penumbra_scene();
  SolverOptions coarse;
  coarse.refine_epsilon = 0.1;
  SolverOptions fine = coarse;
  fine.emitter_epsilon = 0.002;
  for (unsigned long long seed = 1; seed <= 3; ++seed) {
    coarse.seed = fine.seed = seed;
    const Solution a = solve_radiosity(scene, coarse);
    const Solution b = solve_radiosity(scene, fine);
    const double ea = floor_error(a), eb = floor_error(b);
    EXPECT_GT(b.report.links, a.report.links);
    EXPECT_LT(eb, 0.5 * ea) << "seed " << seed;
    EXPECT_LT(eb, 0.02) << "seed " << seed;
  }
}

}  // namespace
}  // namespace relrad
