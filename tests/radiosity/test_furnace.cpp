// Closed-sphere furnace: inside an inward sphere F_ij = A_j / A, so the exact solution is known
// (physics.md) for uniform and for region-wise materials.
#include <gtest/gtest.h>

#include "solver_scenes.hpp"

namespace relrad {
namespace {

// Tolerance 0.5 %: issue 3's furnace check. The tessellated sphere (flat patches, edge 0.25 of
// radius 1) deviates from F_ij = A_j / A by O(edge^2) well below that.
constexpr double kTolerance = 0.005;

TriMesh sphere() { return make_sphere(Eigen::Vector3d::Zero(), 1.0, 0.25, true); }

TEST(Furnace, UniformEmissionAndReflectance) {
  std::vector<Material> mats{test::material(0.0, 1.0)};
  mats[0].reflectance = Spectrum::tabulated({400, 700}, {0.2, 0.8}, Extension::Clamp);
  std::vector<Surface> s;
  s.push_back(test::surface(sphere(), 0, 0.0));
  const Solution sol = solve_radiosity(test::make_scene(std::move(s), mats, 6), SolverOptions{});
  EXPECT_EQ(sol.report.stop_reason, "converged");
  const WavelengthGrid& g = sol.scene.grid;
  for (int b = 0; b < g.bins(); ++b) {
    const double rho = mats[0].reflectance.average(g.lower_nm(b), g.upper_nm(b));
    const double exact = 1.0 / (1.0 - rho);
    for (int i = 0; i < sol.scene.mesh.face_count(); ++i)
      ASSERT_NEAR(sol.reflected(i, b) + sol.emitted(i, b), exact, kTolerance * exact)
          << "patch " << i << " bin " << b;
  }
}

// Each input patch of a subdivided unit-sphere furnace (emits 1, reflects 0.5) receives and
// reflects its exact share, B = E / (1 - rho) = 2 as an area mean over its elements.
void expect_patch_power(const Solution& sol, int base) {
  const PatchMesh& m = sol.scene.mesh;
  for (int b = 0; b < sol.scene.grid.bins(); ++b) {
    std::vector<double> power(base, 0.0), area(base, 0.0);
    for (int i = 0; i < m.face_count(); ++i) {
      ASSERT_LT(m.patch(i), base);
      power[m.patch(i)] += m.area(i) * (sol.reflected(i, b) + sol.emitted(i, b));
      area[m.patch(i)] += m.area(i);
    }
    for (int p = 0; p < base; ++p)
      ASSERT_NEAR(power[p] / area[p], 2.0, kTolerance * 2.0) << "patch " << p << " bin " << b;
  }
}

Scene furnace_sphere() {
  std::vector<Surface> s;
  s.push_back(test::surface(sphere(), 0, 0.0));
  return test::make_scene(std::move(s), {test::material(0.5, 1.0)}, 2);
}

TEST(Furnace, SubdividedElementsKeepEachPatchsPower) {
  // Two rounds of uniform subdivision (the element criterion switched off): the refined
  // mesh is the same closed polyhedron, so each input patch must still receive and reflect its
  // exact share to the unrefined sphere's O(edge^2) (kTolerance). Single elements are not held
  // to it: splitting a flat face shows a +-0.6% variation across it (the same with 16 shadow
  // rays, so not noise), which a closed enclosure should not have; see the solver's known
  // limitations.
  Scene scene = furnace_sphere();
  const int base = scene.mesh.face_count();
  SolverOptions options;
  options.refine_rounds = 2;
  options.element_epsilon = -1.0;  // uniform subdivision: a furnace has no jumps to find
  const Solution sol = solve_radiosity(std::move(scene), options);
  EXPECT_EQ(sol.scene.mesh.face_count(), 16 * base) << "every element split twice";
  EXPECT_EQ(sol.report.refine_rounds, 2);
  expect_patch_power(sol, base);
}

TEST(Furnace, TwoSplitsInOneRoundKeepEachPatchsPower) {
  // The same two splits made in one round (split_levels): one solve fewer, the same mesh.
  Scene scene = furnace_sphere();
  const int base = scene.mesh.face_count();
  SolverOptions options;
  options.refine_rounds = 1;
  options.split_levels = 2;
  options.element_epsilon = -1.0;
  const Solution sol = solve_radiosity(std::move(scene), options);
  EXPECT_EQ(sol.scene.mesh.face_count(), 16 * base) << "every element split twice";
  EXPECT_EQ(sol.report.refine_rounds, 1);
  expect_patch_power(sol, base);
}

TEST(Furnace, TwoHemispheresOfDifferentMaterials) {
  // Split the sphere by the sign of z: upper half emits 2 and reflects 0.3, lower emits 0.5
  // and reflects 0.7. Phi = (sum A_j E_j / A) / (1 - sum A_j rho_j / A), B_i = E_i + rho_i Phi.
  const TriMesh full = sphere();
  TriMesh half[2];
  for (auto f : full.faces()) {
    std::vector<TriMesh::Point> p;
    for (auto v : full.fv_range(f)) p.push_back(full.point(v));
    TriMesh& m = half[(p[0][2] + p[1][2] + p[2][2]) > 0.0 ? 0 : 1];
    m.add_face(m.add_vertex(p[0]), m.add_vertex(p[1]), m.add_vertex(p[2]));
  }
  std::vector<Surface> s;
  s.push_back(test::surface(half[0], 0, 0.0, "upper"));
  s.push_back(test::surface(half[1], 1, 0.0, "lower"));
  const std::vector<Material> mats{test::material(0.3, 2.0), test::material(0.7, 0.5)};
  const Solution sol = solve_radiosity(test::make_scene(std::move(s), mats, 3), SolverOptions{});
  const PatchMesh& m = sol.scene.mesh;
  const double e[2] = {2.0, 0.5}, rho[2] = {0.3, 0.7};
  double ae = 0.0, arho = 0.0;
  for (int i = 0; i < m.face_count(); ++i) {
    ae += m.area(i) * e[m.material(i)];
    arho += m.area(i) * rho[m.material(i)];
  }
  const double phi = (ae / m.total_area()) / (1.0 - arho / m.total_area());
  for (int i = 0; i < m.face_count(); ++i)
    for (int b = 0; b < sol.scene.grid.bins(); ++b) {
      const double exact = e[m.material(i)] + rho[m.material(i)] * phi;
      ASSERT_NEAR(sol.reflected(i, b) + sol.emitted(i, b), exact, kTolerance * exact)
          << "patch " << i << " bin " << b;
    }
}

}  // namespace
}  // namespace relrad
