// Same seed, any thread count: bitwise identical output.
#include <gtest/gtest.h>

#include "solver_scenes.hpp"

namespace relrad {
namespace {

TEST(SolverDeterminism, BitwiseIdenticalForOneTwoAndEightThreads) {
  const Scene scene = test::cornell_scene(0.08);
  Solution ref;
  for (int threads : {1, 2, 8}) {
    SolverOptions opt;
    opt.threads = threads;
    opt.seed = 7;
    Solution s = solve_radiosity(scene, opt);
    EXPECT_EQ(s.report.threads, threads);
    if (threads == 1) {
      ref = std::move(s);
      continue;
    }
    ASSERT_EQ(s.reflected.rows(), ref.reflected.rows());
    EXPECT_TRUE((s.reflected.array() == ref.reflected.array()).all()) << threads << " threads";
    EXPECT_TRUE((s.vertex_reflected.array() == ref.vertex_reflected.array()).all());
    EXPECT_EQ(s.report.links, ref.report.links);
    EXPECT_EQ(s.report.iterations, ref.report.iterations);
  }
}

TEST(SolverDeterminism, SubdivisionOfSeveralSplitsARoundIsTheSameForAnyThreadCount) {
  // The marks, the splits and the rounds' solves: the refined mesh and its values bitwise.
  const Scene scene = test::cornell_scene(0.15);
  Solution ref;
  for (int threads : {1, 2, 8}) {
    SolverOptions opt;
    opt.threads = threads;
    opt.refine_rounds = 1;
    opt.split_levels = 3;
    opt.element_epsilon = 0.05;
    Solution s = solve_radiosity(scene, opt);
    if (threads == 1) {
      // One split of every element makes 4x the faces; more needs elements split twice or
      // more (696 -> 3,884 faces when written).
      EXPECT_GT(s.scene.mesh.face_count(), 4 * scene.mesh.face_count())
          << "the round split elements several times";
      ref = std::move(s);
      continue;
    }
    ASSERT_EQ(s.scene.mesh.face_count(), ref.scene.mesh.face_count()) << threads << " threads";
    for (int v = 0; v < s.scene.mesh.vertex_count(); ++v)
      ASSERT_EQ(s.scene.mesh.point(v), ref.scene.mesh.point(v)) << threads << " threads";
    EXPECT_TRUE((s.reflected.array() == ref.reflected.array()).all()) << threads << " threads";
    EXPECT_EQ(s.report.links, ref.report.links);
  }
}

TEST(SolverDeterminism, SeedChangesOnlyTheNoise) {
  const Scene scene = test::cornell_scene(0.1);
  SolverOptions a, b;
  b.seed = 99;
  const Solution sa = solve_radiosity(scene, a), sb = solve_radiosity(scene, b);
  EXPECT_FALSE((sa.reflected.array() == sb.reflected.array()).all());
  // Floor mean radiosity: different shadow-ray streams agree within 1 % (the Cornell test's
  // discretisation tolerance; noise must stay below it).
  EXPECT_NEAR(test::surface_mean_radiosity(sa, 0), test::surface_mean_radiosity(sb, 0),
              0.01 * test::surface_mean_radiosity(sa, 0));
}

}  // namespace
}  // namespace relrad
