// WavelengthGrid: log spacing, the range a speed needs, bin look-up, bin averages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "radiosity/spectrum.hpp"
#include "radiosity/wavelength_grid.hpp"

namespace relrad {
namespace {

TEST(WavelengthGrid, LogSpacedEdges) {
  const WavelengthGrid g(100.0, 3000.0, 64);
  ASSERT_EQ(g.bins(), 64);
  EXPECT_EQ(g.min_nm(), 100.0);
  EXPECT_EQ(g.max_nm(), 3000.0);
  const double ratio = std::pow(30.0, 1.0 / 64);
  for (int i = 0; i < g.bins(); ++i) {
    // Each edge from exp(log min + i step): a few ulps of relative error.
    EXPECT_NEAR(g.upper_nm(i) / g.lower_nm(i), ratio, 1e-13) << i;
    EXPECT_NEAR(g.center_nm(i), std::sqrt(g.lower_nm(i) * g.upper_nm(i)), 1e-12);
    EXPECT_NEAR(g.width_nm(i), g.upper_nm(i) - g.lower_nm(i), 0.0);
  }
  EXPECT_THROW(WavelengthGrid(0.0, 100.0, 4), std::invalid_argument);
  EXPECT_THROW(WavelengthGrid(200.0, 100.0, 4), std::invalid_argument);
  EXPECT_THROW(WavelengthGrid(100.0, 200.0, 0), std::invalid_argument);
  EXPECT_THROW(WavelengthGrid::for_max_beta(1.0), std::invalid_argument);
}

TEST(WavelengthGrid, RangeForSpeed) {
  // physics.md: at 0.8c, D = 1/3 straight ahead and 3 behind, so the window 360-830 nm needs
  // 360/3 = 120 nm to 830*3 = 2490 nm in the scene frame, widened by the margin.
  EXPECT_NEAR(doppler_min(0.8), 1.0 / 3.0, 1e-15);
  const WavelengthGrid g = WavelengthGrid::for_max_beta(0.8);
  // Default width: bins of at most 2%, ceil(ln(2490 / 120) / ln 1.02) = ceil(153.1) = 154.
  EXPECT_EQ(g.bins(), 154);
  EXPECT_LE(std::pow(g.max_nm() / g.min_nm(), 1.0 / g.bins()), default_bin_ratio);
  EXPECT_EQ(WavelengthGrid::for_max_beta(0.9).bins(), 191);
  EXPECT_EQ(default_bins(400.0, 700.0), 29);
  EXPECT_EQ(default_bins(500.0, 510.0), 1) << "exactly one width";
  EXPECT_EQ(default_bins(500.0, 500.5), 1);
  EXPECT_NEAR(g.min_nm(), 120.0 * (1 - grid_margin), 1e-12);
  EXPECT_NEAR(g.max_nm(), 2490.0 * (1 + grid_margin), 1e-10);
  for (double b : {0.0, 0.3, 0.8, 0.9, 0.99, 0.999}) {
    const WavelengthGrid gb = WavelengthGrid::for_max_beta(b, 32);
    const double k = doppler_min(b);
    // Every scene wavelength an observer at speed b can see, lambda' / D for D in [k, 1/k].
    EXPECT_NE(gb.bin_of(observer_min_nm * k), -1) << b;
    EXPECT_NE(gb.bin_of(observer_max_nm / k), -1) << b;
    EXPECT_NE(gb.bin_of(observer_min_nm), -1) << b;
    EXPECT_NE(gb.bin_of(observer_max_nm), -1) << b;
  }
}

TEST(WavelengthGrid, MaxBetaSupportedInvertsForMaxBeta) {
  for (double b : {0.1, 0.5, 0.8, 0.9, 0.99}) {
    const double got = WavelengthGrid::for_max_beta(b).max_beta_supported();
    // The margin widens the range by grid_margin relative; d beta / (dk / k) = -(1 - b^2), so
    // the supported speed exceeds b by (1 - b^2) * grid_margin < 1e-9.
    EXPECT_GE(got, b);
    EXPECT_NEAR(got, b, 1e-9) << b;
  }
  EXPECT_EQ(WavelengthGrid(observer_min_nm, observer_max_nm, 8).max_beta_supported(), 0.0);
  EXPECT_EQ(WavelengthGrid(400.0, 700.0, 8).max_beta_supported(), 0.0);
  // A grid wide on one side only is limited by the other side.
  EXPECT_NEAR(WavelengthGrid(120.0, 1000.0, 8).max_beta_supported(),
              WavelengthGrid(100.0, 1000.0, 8).max_beta_supported(), 1e-15);
}

TEST(WavelengthGrid, BinOfAgreesWithEdgeSearch) {
  const WavelengthGrid g = WavelengthGrid::for_max_beta(0.9, 64);
  const auto& e = g.edges_nm();
  for (int i = 0; i < g.bins(); ++i) {
    EXPECT_EQ(g.bin_of(e[i]), i);
    EXPECT_EQ(g.bin_of(g.center_nm(i)), i);
    EXPECT_EQ(g.bin_of(std::nextafter(e[i + 1], 0.0)), i);
  }
  EXPECT_EQ(g.bin_of(g.max_nm()), g.bins() - 1);
  EXPECT_EQ(g.bin_of(std::nextafter(g.min_nm(), 0.0)), -1);
  EXPECT_EQ(g.bin_of(std::nextafter(g.max_nm(), 1e9)), -1);
  EXPECT_EQ(g.bin_of(std::nan("")), -1);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(std::log(g.min_nm()), std::log(g.max_nm()));
  for (int n = 0; n < 100000; ++n) {
    const double l = std::exp(u(rng));
    const int want = static_cast<int>(std::upper_bound(e.begin(), e.end(), l) - e.begin()) - 1;
    ASSERT_EQ(g.bin_of(l), std::min(want, g.bins() - 1)) << l;
  }
}

TEST(WavelengthGrid, DopplerShiftMovesEveryBinEqually) {
  const WavelengthGrid g(100.0, 3200.0, 50);
  const double ratio = g.upper_nm(0) / g.lower_nm(0);
  for (int m : {-7, 3, 12}) {
    const double d = std::pow(ratio, m);
    for (int i = std::max(0, -m); i < std::min(g.bins(), g.bins() - m); ++i)
      EXPECT_EQ(g.bin_of(g.center_nm(i) * d), i + m) << i << " " << m;
  }
}

TEST(WavelengthGrid, BinAverages) {
  const WavelengthGrid g = WavelengthGrid::for_max_beta(0.9, 64);
  const Spectrum bb = Spectrum::blackbody(5762.0);
  const Spectrum tab = Spectrum::tabulated({400, 500, 700}, {0.2, 0.9, 0.5}, Extension::Zero);
  for (const Spectrum& s : {bb, tab, Spectrum::uniform(0.3)}) {
    const Eigen::VectorXd avg = bin_averages(s, g);
    ASSERT_EQ(avg.size(), g.bins());
    double sum = 0.0;
    for (int i = 0; i < g.bins(); ++i) sum += avg[i] * g.width_nm(i);
    // Exact (or 1e-9) integrals per bin add up to the integral over the grid.
    EXPECT_NEAR(sum / s.integral(g.min_nm(), g.max_nm()), 1.0, 1e-9) << s.describe();
  }
  const Eigen::VectorXd flat = bin_averages(Spectrum::uniform(0.3), g);
  EXPECT_NEAR((flat.array() - 0.3).abs().maxCoeff(), 0.0, 1e-15);
  const Eigen::VectorXd t = bin_averages(tab, g);
  EXPECT_EQ(t[0], 0.0);  // zero extension far outside the data
  EXPECT_GT(t[g.bin_of(500.0)], 0.5);
}

}  // namespace
}  // namespace relrad
