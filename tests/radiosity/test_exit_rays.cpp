// Cosine rays from the elements (radiosity/exit_rays.hpp): the open fraction that lets a
// cluster's light reach only the parts of it that the light can reach.
#include <gtest/gtest.h>

#include "mesh/patch_mesh.hpp"
#include "mesh/primitives.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/exit_rays.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using test::mean_over;
using V = Eigen::Vector3d;

// A 1 m floor (y = 0, facing up) in two halves, x < 0.5 and x > 0.5, and a plate facing down
// 1 mm above the first half (a frame's rail over a niche floor, a sheet before a board):
// surfaces 0 (covered half), 1 (open half), 2 (plate).
PatchMesh covered_floor() {
  PatchMesh m;
  m.append(make_rectangle(V(0, 0, 0), V(0, 0, 1), V(0.5, 0, 0)), 0, "covered");
  m.append(make_rectangle(V(0.5, 0, 0), V(0, 0, 1), V(0.5, 0, 0)), 0, "open");
  m.append(make_rectangle(V(-0.01, 0.001, -0.01), V(0.51, 0, 0), V(0, 0, 1.02)), 0, "plate");
  return m;
}

TEST(OpenFractions, AFloorUnderAPlateOneMillimetreUpIsCoveredItsNeighbourIsOpen) {
  const PatchMesh m = covered_floor();
  ASSERT_GT(m.normal(0).y(), 0.99);
  ASSERT_LT(m.normal(m.face_count() - 1).y(), -0.99) << "the plate faces the floor";
  const RayEngine engine(m);
  // Within 1 cm: the plate's face 1 mm up closes the covered half's hemisphere but for rays
  // leaving within about 1 degree of the floor.
  const RayReach reach = ray_reach(m, engine, 256, 1);
  const std::vector<double> covered = open_fractions(reach, 0.01);
  EXPECT_LT(mean_over(m, covered, 0), 0.05);
  EXPECT_GT(mean_over(m, covered, 1), 0.95) << "only rays skimming into the gap end that close";
  // Without a distance, only back sides close a hemisphere: the plate's front hides nothing.
  const std::vector<double> backs_only = open_fractions(reach);
  EXPECT_NEAR(mean_over(m, backs_only, 0), 1.0, 1e-12);
  EXPECT_NEAR(mean_over(m, backs_only, 1), 1.0, 1e-12);
}

}  // namespace
}  // namespace relrad
