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

// A closed box with a lamp hung 1 cm below the ceiling and an occluding block: at a coarse
// refinement threshold most transport runs over cluster links. A cluster that mixed the lamp
// with the ceiling around and above it (which sees only the lamp's back) carried the lamp's
// power with the cluster's mean form factor and lost 20-30 % of it; the power landing on the
// lamp's back must be booked as absorbed, not lost.
//
// The balance is a sum of many Monte Carlo link estimates (4 shadow rays each), so it is
// checked over four seeds. At the default threshold (0.005) every seed keeps 0.5 %: -0.03 to
// +0.07 % lost over 8 seeds. Coarser thresholds lost more while a cluster sent its mean
// radiosity with its mean form factor (8 seeds: mean 0.57 % at 0.05, 0.87 % at 0.2, single
// seeds up to 1.7 %); with radiosity-weighted cluster links (SolverOptions::
// radiosity_weighted) the means are 0.20 % and 0.30 % (single seeds -0.6 to +1.1 %), so the
// four seeds' mean must keep 0.5 % there too.
TEST(Energy, ClosedBoxConservesAtEveryRefinementThreshold) {
  const Scene scene = test::closed_lamp_box(0.1, 0.05, 0.1);
  for (double epsilon : {0.005, 0.05, 0.2}) {
    double mean_loss = 0.0;
    for (unsigned long long seed = 1; seed <= 4; ++seed) {
      SolverOptions opt;
      opt.refine_epsilon = epsilon;
      opt.escape_rays = 64;
      opt.seed = seed;
      const SolverReport r = solve_radiosity(scene, opt).report;
      EXPECT_EQ(r.stop_reason, "converged");
      EXPECT_EQ(r.escaped_w, 0.0);  // closed
      EXPECT_GT(r.absorbed_back_w, 0.0);  // the ceiling sees the lamp's back
      const double loss = 1.0 - r.absorbed_w / r.emitted_w;
      if (epsilon == 0.005) {
        EXPECT_NEAR(loss, 0.0, kTolerance) << "seed " << seed;
      }
      mean_loss += loss / 4;
    }
    EXPECT_NEAR(mean_loss, 0.0, kTolerance) << "epsilon " << epsilon;
  }
}

// Visibility splits (SolverOptions::visibility_epsilon): a cluster link whose shadow rays are
// partly blocked is split, and one the test kept takes fresh rays. Kept with its test's own
// rays it was biased (kept at full visibility whenever its 4 rays passed): without class links
// this box gained 0.83% of its power over four seeds at visibility_epsilon 0.01 (the plain
// solve loses 0.28%); with fresh rays it loses 0.14%. With class links the test skipped the
// pairs whose first rays all fell on back-facing patches (common at per-class ends) while the
// others took fresh rays: the box lost 0.88% (the plain solve 0.25%); testing every pair it
// loses 0.31%.
TEST(Energy, VisibilitySplitsKeepTheBalance) {
  const Scene scene = test::closed_lamp_box(0.1, 0.05, 0.1, true);
  for (const bool class_links : {false, true}) {
    SolverOptions opt;
    opt.refine_epsilon = 0.05;
    opt.class_links = class_links;
    opt.escape_rays = 64;
    const long long plain_links = solve_radiosity(scene, opt).report.links;
    opt.visibility_epsilon = 0.01;
    double mean_loss = 0.0;
    for (unsigned long long seed = 1; seed <= 4; ++seed) {
      opt.seed = seed;
      const SolverReport r = solve_radiosity(scene, opt).report;
      EXPECT_EQ(r.stop_reason, "converged");
      if (seed == 1) {
        EXPECT_GT(r.links, plain_links) << "the splits made more links, class links " << class_links;
      }
      mean_loss += (1.0 - r.absorbed_w / r.emitted_w) / 4;
    }
    EXPECT_NEAR(mean_loss, 0.0, kTolerance) << "class links " << class_links;
  }
}

}  // namespace
}  // namespace relrad
