// ReflectedXyzTable: the cached colour weights of binned radiance against ObservedRadiance.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "radiosity/wavelength_grid.hpp"
#include "view/observed_radiance.hpp"
#include "view/reflected_xyz_table.hpp"

namespace relrad {
namespace {

constexpr double float_eps = 0x1.0p-24;  // unit roundoff of float

/// Exact W_i(D) (3 per bin) from ObservedRadiance, one unit bin at a time.
std::vector<Eigen::Vector3d> exact_weights(const ObservedRadiance& observed, double d) {
  const int bins = observed.grid().bins();
  std::vector<Eigen::Vector3d> w(bins);
  std::vector<double> unit(bins, 0.0);
  for (int i = 0; i < bins; ++i) {
    unit[i] = 1.0;
    w[i] = observed.reflected_xyz(unit, d);
    unit[i] = 0.0;
  }
  return w;
}

struct TableCase {
  ViewMode mode;
  double beta;
};

class ReflectedXyzTableTest : public ::testing::TestWithParam<TableCase> {};

TEST_P(ReflectedXyzTableTest, SmallErrorAndAgreesWithObservedRadiance) {
  const auto [mode, beta] = GetParam();
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(beta);
  const ObservedRadiance observed(grid, mode);
  // The renderer's range: D over [gamma (1 - b), gamma (1 + b)], with its 1e-9 margin.
  const double d_min = doppler_min(beta) * (1.0 + 1e-9), d_max = 1.0 / doppler_min(beta) * (1.0 - 1e-9);
  const ReflectedXyzTable table(observed, d_min, d_max);
  // Bound: linear interpolation in ln D errs by h^2 / 8 max|f''| (h = ln(d_max / d_min) / 4095
  // = 7.2e-4 at beta 0.9) on smooth stretches, relative curvature at most (5 + lambda / w)^2
  // with w >= 12 nm the scale of the CIE functions (lambda / w <= 70): 3.6e-4 relative to the
  // weight itself, so at most that relative to the largest weight; where a bin enters the
  // window the weight has a kink, costing h / 4 x its slope jump ~ xbar(360) x 360 nm x h,
  // ~1e-6 of the largest weight. Plus float storage (2 roundoffs).
  const double h = std::log(d_max / d_min) / (table.rows() - 1);
  const double bound = h * h / 8.0 * 75.0 * 75.0 + 2.0 * float_eps;
  std::printf("mode %s beta %.2f: max_error %.3g (bound %.3g)\n", to_string(mode), beta,
              table.max_error(), bound);
  EXPECT_GT(table.max_error(), 0.0);
  EXPECT_LE(table.max_error(), bound);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> radiance(grid.bins());
  std::vector<float> radiance_f(grid.bins());
  for (int trial = 0; trial < 200; ++trial) {
    const double d = d_min * std::pow(d_max / d_min, unit(rng));
    for (int i = 0; i < grid.bins(); ++i) {
      radiance_f[i] = static_cast<float>(unit(rng));
      radiance[i] = radiance_f[i];
    }
    ASSERT_TRUE(table.usable(d));
    const Eigen::Vector3d got = table.xyz(radiance_f.data(), d);
    const Eigen::Vector3d want = observed.reflected_xyz(radiance, d);
    const std::vector<Eigen::Vector3d> w = exact_weights(observed, d);
    double largest = 0.0;
    for (const Eigen::Vector3d& wi : w) largest = std::max(largest, wi.cwiseAbs().maxCoeff());
    double sum = 0.0;
    for (double r : radiance) sum += r;
    for (int c = 0; c < 3; ++c) {
      double size = 0.0;
      for (int i = 0; i < grid.bins(); ++i) size += radiance[i] * std::abs(w[i][c]);
      // The table's own measure (see max_error()): 2x off the midpoints, 1.01 for the change of
      // the largest weight (D^-5) within a step; the float dot product of non-negative terms
      // errs by (bins + 2) roundoffs of its size.
      const double tolerance = 2.02 * table.max_error() * largest * sum +
                               (grid.bins() + 2) * float_eps * size;
      EXPECT_NEAR(got[c], want[c], tolerance) << "D " << d << " channel " << c;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, ReflectedXyzTableTest,
                         ::testing::Values(TableCase{ViewMode::Full, 0.9},
                                           TableCase{ViewMode::Full, 0.5},
                                           TableCase{ViewMode::Chang1996, 0.9},
                                           TableCase{ViewMode::Searchlight, 0.9}));

TEST(ReflectedXyzTable, UncoveredDopplerFactorsAreNotUsable) {
  // A grid for beta 0.5 and a table spanning the D of beta 0.9: the ends need wavelengths
  // the grid lacks, the middle (D near 1) does not.
  const ObservedRadiance observed(WavelengthGrid::for_max_beta(0.5, 32), ViewMode::Full);
  const double k = doppler_min(0.9);
  const ReflectedXyzTable table(observed, k, 1.0 / k, 512);
  EXPECT_TRUE(table.usable(1.0));
  EXPECT_TRUE(table.usable(0.8));
  EXPECT_FALSE(table.usable(0.3));
  EXPECT_FALSE(table.usable(3.0));
  EXPECT_FALSE(table.usable(0.5 * k));  // outside the table itself
  // With truncation every row in the table is usable.
  const ObservedRadiance truncating(WavelengthGrid::for_max_beta(0.5, 32), ViewMode::Full, true);
  const ReflectedXyzTable all(truncating, k, 1.0 / k, 512);
  EXPECT_TRUE(all.usable(0.3));
  EXPECT_TRUE(all.usable(3.0));
}

}  // namespace
}  // namespace relrad
