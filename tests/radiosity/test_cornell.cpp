// A Cornell-like box: the default solve against a 4x finer reference solve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "radiosity/cie.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

// Area-weighted mean luminance of one surface, cd m^-2: 683 sum_b (B_b / pi) int_bin ybar.
double surface_luminance(const Solution& s, int surface_index) {
  const WavelengthGrid& g = s.scene.grid;
  double num = 0.0, den = 0.0;
  for (int f = 0; f < s.scene.mesh.face_count(); ++f) {
    if (s.scene.mesh.surface(f) != surface_index) continue;
    double y = 0.0;
    for (int b = 0; b < g.bins(); ++b) {
      const double ybar = cie_cumulative(g.upper_nm(b))[1] - cie_cumulative(g.lower_nm(b))[1];
      y += (s.reflected(f, b) + s.emitted(f, b)) / std::numbers::pi * ybar;
    }
    num += s.scene.mesh.area(f) * luminous_efficacy * y;
    den += s.scene.mesh.area(f);
  }
  return num / den;
}

TEST(Cornell, DefaultSolveAgreesWithFourTimesFinerReference) {
  const double edge = 0.1;  // default: ~1.4k patches
  const Solution coarse = solve_radiosity(test::cornell_scene(edge), SolverOptions{});
  const Solution fine = solve_radiosity(test::cornell_scene(edge / 2), SolverOptions{});
  EXPECT_GT(fine.scene.mesh.face_count(), 3 * coarse.scene.mesh.face_count());
  // Measure: RMS over the walls (floor, ceiling, back, left, right, block) of the relative
  // difference of area-averaged radiosity summed over bins, per bin too.
  const char* names[] = {"floor", "ceiling", "back", "left", "right", "light", "block"};
  double sum2 = 0.0;
  int walls = 0;
  for (int w : {0, 1, 2, 3, 4, 6}) {
    const double c = test::surface_mean_radiosity(coarse, w);
    const double f = test::surface_mean_radiosity(fine, w);
    std::printf("%-8s mean radiosity %.4f (reference %.4f) W/m^2, luminance %.3f cd/m^2\n",
                names[w], c, f, surface_luminance(coarse, w));
    sum2 += (c - f) * (c - f) / (f * f);
    ++walls;
  }
  const double rms = std::sqrt(sum2 / walls);
  std::printf("RMS relative difference of wall means: %.4f; patches %d vs %d\n", rms,
              coarse.scene.mesh.face_count(), fine.scene.mesh.face_count());
  // Tolerance 1 %: the refinement threshold (refine_epsilon = 0.5 % of the mean radiosity per
  // link, with errors of both signs) and the 4-ray visibility noise average out over a wall;
  // a wall mean that moves by more than 1 % under 4x refinement means the default is too coarse.
  EXPECT_LT(rms, 0.01);
}

}  // namespace
}  // namespace relrad
