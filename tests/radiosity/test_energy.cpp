// Energy balance: at convergence every emitted watt is absorbed or escapes. Escape is measured
// independently of the links (cosine rays from every patch), so this checks the link form
// factors' row sums, not an identity.
#include <gtest/gtest.h>

#include "solver_scenes.hpp"

namespace relrad {
namespace {

// Tolerance 0.5 %: issue 3's energy check.
constexpr double kTolerance = 0.005;

TEST(Energy, ClosedSphereAbsorbsAllEmittedPower) {
  std::vector<Surface> s;
  s.push_back(test::surface(make_sphere(Eigen::Vector3d::Zero(), 1.0, 0.25, true), 0, 0.0));
  const Solution sol =
      solve_radiosity(test::make_scene(std::move(s), {test::material(0.6, 1.0)}), SolverOptions{});
  const SolverReport& r = sol.report;
  EXPECT_GT(r.emitted_w, 0.0);
  EXPECT_NEAR(r.absorbed_w, r.emitted_w, kTolerance * r.emitted_w);
  EXPECT_EQ(r.escaped_w, 0.0);  // closed: no ray leaves
}

TEST(Energy, OpenParallelSquares) {
  using V = Eigen::Vector3d;
  std::vector<Surface> s;
  s.push_back(test::surface(make_rectangle(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)), 0, 0.1, "a"));
  s.push_back(test::surface(make_rectangle(V(0, 0, 1), V(0, 1, 0), V(1, 0, 0)), 1, 0.1, "b"));
  SolverOptions opt;
  opt.escape_rays = 64;
  const Solution sol = solve_radiosity(
      test::make_scene(std::move(s), {test::material(0.8, 1.0), test::material(0.5)}), opt);
  const SolverReport& r = sol.report;
  EXPECT_GT(r.escaped_w, 0.5 * r.emitted_w);  // F = 0.2: most light leaves
  EXPECT_NEAR(r.absorbed_w + r.escaped_w, r.emitted_w, kTolerance * r.emitted_w);
}

TEST(Energy, CornellBoxOpenFront) {
  SolverOptions opt;
  opt.escape_rays = 64;
  const Solution sol = solve_radiosity(test::cornell_scene(0.1), opt);
  const SolverReport& r = sol.report;
  EXPECT_EQ(r.stop_reason, "converged");
  EXPECT_GT(r.escaped_w, 0.0);
  EXPECT_NEAR(r.absorbed_w + r.escaped_w, r.emitted_w, kTolerance * r.emitted_w);
}

}  // namespace
}  // namespace relrad
