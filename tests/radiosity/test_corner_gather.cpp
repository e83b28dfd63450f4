// Corner irradiances (radiosity/corner_gather.hpp): what view shows between the elements of a
// floor under a near lamp, against the closed form of a point's form factor to the lamp's
// rectangle (no code shared with the solver).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "closed_forms.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using V = Eigen::Vector3d;

constexpr double kLampHeight = 0.3, kLamp0 = 0.4, kLamp1 = 0.6;  // m
constexpr double kFloorRho = 0.5;

// A 1 m floor at 10 cm elements under a 0.2 m lamp 0.3 m above it: the direct irradiance
// falls by half within 0.2 m of the lamp's foot, so an element's corners differ by up to a
// third from its mean. Nothing else reflects (the lamp is black), so the floor's radiosity is
// rho x the lamp's exitance x the point's form factor to it.
Scene lamp_floor_scene() {
  std::vector<Surface> s;
  s.push_back(test::surface(make_rectangle(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)), 0, 0.1, "floor"));
  s.push_back(test::surface(make_rectangle(V(kLamp0, kLamp0, kLampHeight), V(0, kLamp1 - kLamp0, 0),
                                           V(kLamp1 - kLamp0, 0, 0)),
                            1, 0.05, "lamp"));
  return test::make_scene(std::move(s), {test::material(kFloorRho), test::material(0.0, 20.0)});
}

struct ViewError {
  double rms = 0.0, worst = 0.0;  // relative to the floor's largest exact value
};

// Over the floor's faces at least 0.1 m from its edge, at a 6 x 6 grid of barycentric points
// per face: the interpolant of the vertex values (what view shows) against the closed form.
ViewError floor_view_error(const Solution& sol) {
  const PatchMesh& m = sol.scene.mesh;
  const double exitance = test::surface_exitance(sol, 1);  // the lamp's
  const auto exact = [&](const V& p) {
    return kFloorRho * exitance *
           test::rectangle_form_factor(p.x(), p.y(), kLampHeight, kLamp0, kLamp1, kLamp0, kLamp1);
  };
  const double peak = exact(V(0.5, 0.5, 0.0));
  ViewError e;
  int count = 0;
  constexpr int k = 6;
  for (int f = 0; f < m.face_count(); ++f) {
    if (m.surface(f) != 0) continue;
    const auto t = m.triangle(f);
    const V a = m.point(t[0]), b = m.point(t[1]), c = m.point(t[2]);
    if (std::min({a.x(), a.y(), b.x(), b.y(), c.x(), c.y()}) < 0.1 ||
        std::max({a.x(), a.y(), b.x(), b.y(), c.x(), c.y()}) > 0.9)
      continue;
    const double va = test::band_total(sol.scene, sol.vertex_reflected, t[0]),
                 vb = test::band_total(sol.scene, sol.vertex_reflected, t[1]),
                 vc = test::band_total(sol.scene, sol.vertex_reflected, t[2]);
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        const double u = (i + 1.0 / 3.0) / k, v = (j + 1.0 / 3.0) / k;
        const double shown = (1 - u - v) * va + u * vb + v * vc;
        const double d = std::abs(shown - exact(a + u * (b - a) + v * (c - a))) / peak;
        e.worst = std::max(e.worst, d);
        e.rms += d * d;
        ++count;
      }
  }
  e.rms = std::sqrt(e.rms / std::max(count, 1));
  return e;
}

Solution solve(bool corners) {
  SolverOptions o;
  o.threads = 1;
  o.corner_gather = corners;
  return solve_radiosity(lamp_floor_scene(), o);
}

// Measured: RMS 0.0162 -> 0.0080 of the peak, worst 0.0822 -> 0.0356. Required: both at
// most 0.6 of what the element means alone give, so a change that drops the corners or
// shares them wrongly fails (a per-link share with near pairs taking part made the Cornell
// box's view error 0.0102 -> 0.0242).
TEST(CornerGather, VertexValuesFollowTheLampsFalloff) {
  const Solution plain = solve(false), corners = solve(true);
  const ViewError a = floor_view_error(plain), b = floor_view_error(corners);
  EXPECT_LT(b.rms, 0.6 * a.rms) << "plain " << a.rms << ", corners " << b.rms;
  EXPECT_LT(b.worst, 0.6 * a.worst) << "plain " << a.worst << ", corners " << b.worst;
}

// The corners change what view shows, not the solution: the element values are the same bits.
TEST(CornerGather, ElementValuesUnchanged) {
  const Solution plain = solve(false), corners = solve(true);
  ASSERT_EQ(plain.reflected.rows(), corners.reflected.rows());
  EXPECT_TRUE((plain.reflected.array() == corners.reflected.array()).all());
}

// Never negative, and each face's three corners keep its mean: the mean over a face of the
// vertex values, before the reconstruction's averaging, is the face mean. After it, the
// interpolant's mean over the floor keeps the floor's mean within the reconstruction's own
// 0.5% (the same test without corners gives about the same).
TEST(CornerGather, NonNegativeAndTheFloorsMeanKept) {
  const Solution s = solve(true);
  const PatchMesh& m = s.scene.mesh;
  EXPECT_GE(s.vertex_reflected.minCoeff(), 0.0f);
  double elements = 0.0, view = 0.0;
  for (int f = 0; f < m.face_count(); ++f) {
    if (m.surface(f) != 0) continue;
    const auto t = m.triangle(f);
    elements += m.area(f) * test::band_total(s.scene, s.reflected, f);
    double mean = 0.0;
    for (int v : t) mean += test::band_total(s.scene, s.vertex_reflected, v) / 3.0;
    view += m.area(f) * mean;
  }
  EXPECT_NEAR(view / elements, 1.0, 0.005);
}

}  // namespace
}  // namespace relrad
