// Same seed, any thread count: bitwise identical output.
#include <gtest/gtest.h>

#include <algorithm>

#include "solver_scenes.hpp"

namespace relrad {
namespace {

// Solves scene with options at 1, 2 and 8 threads, expects the mesh (subdivision rounds
// refine it), the values and the counts of 2 and 8 bitwise those of 1, and returns 1's.
Solution same_for_every_thread_count(const Scene& scene, SolverOptions options) {
  Solution ref;
  for (int threads : {1, 2, 8}) {
    options.threads = threads;
    Solution s = solve_radiosity(scene, options);
    EXPECT_EQ(s.report.threads, threads);
    if (threads == 1) {
      ref = std::move(s);
      continue;
    }
    EXPECT_EQ(s.scene.mesh.face_count(), ref.scene.mesh.face_count()) << threads << " threads";
    EXPECT_EQ(s.scene.mesh.vertex_count(), ref.scene.mesh.vertex_count()) << threads << " threads";
    for (int v = 0; v < std::min(s.scene.mesh.vertex_count(), ref.scene.mesh.vertex_count()); ++v)
      EXPECT_EQ(s.scene.mesh.point(v), ref.scene.mesh.point(v)) << threads << " threads, vertex " << v;
    if (s.reflected.rows() != ref.reflected.rows()) continue;  // reported by the counts above
    EXPECT_TRUE((s.reflected.array() == ref.reflected.array()).all()) << threads << " threads";
    EXPECT_TRUE((s.vertex_reflected.array() == ref.vertex_reflected.array()).all());
    EXPECT_EQ(s.report.links, ref.report.links);
    EXPECT_EQ(s.report.iterations, ref.report.iterations);
  }
  return ref;
}

TEST(SolverDeterminism, BitwiseIdenticalForOneTwoAndEightThreads) {
  SolverOptions options;
  options.seed = 7;
  same_for_every_thread_count(test::cornell_scene(0.08), options);
}

TEST(SolverDeterminism, SubdivisionOfSeveralSplitsARoundIsTheSameForAnyThreadCount) {
  // The marks, the splits and the rounds' solves: the refined mesh and its values bitwise.
  const Scene scene = test::cornell_scene(0.15);
  SolverOptions options;
  options.refine_rounds = 1;
  options.split_levels = 3;
  options.element_epsilon = 0.05;
  const Solution s = same_for_every_thread_count(scene, options);
  // One split of every element makes 4x the faces; more needs elements split twice or more
  // (696 -> 3,884 faces when written).
  EXPECT_GT(s.scene.mesh.face_count(), 4 * scene.mesh.face_count())
      << "the round split elements several times";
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
