// The per-emitter cache of shifted colour integrals.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "radiosity/cie.hpp"
#include "radiosity/wavelength_grid.hpp"
#include "view/emission_xyz_table.hpp"

namespace relrad {
namespace {

// Colour-relative error, the table's own metric: max_c |got_c - exact_c| / max_c |exact_c|.
double colour_err(const Eigen::Vector3d& got, const Eigen::Vector3d& exact) {
  return (got - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff();
}

TEST(EmissionXyzTable, BlackbodiesMatchExactQuadrature) {
  for (double beta : {0.5, 0.99}) {
    const double k = doppler_min(beta);
    for (double t : {1500.0, 3000.0, 6500.0, 30000.0}) {
      const Spectrum bb = Spectrum::blackbody(t);
      const EmissionXyzTable table(bb, k, 1.0 / k);
      ASSERT_TRUE(table.enabled());
      EXPECT_LT(table.max_error(), 1e-8) << t;  // documented: <= 2.5e-9 measured
      std::mt19937 rng(static_cast<unsigned>(t));
      std::uniform_real_distribution<double> u(std::log(k), -std::log(k));
      for (int i = 0; i < 50; ++i) {
        const double d = std::exp(u(rng));
        // Midpoints are where a cubic errs most, but not a strict bound: 10x headroom.
        EXPECT_LT(colour_err(table.shifted_integral(d), shifted_cmf_integral(bb, d)), 1e-7)
            << t << " " << d;
      }
    }
  }
}

TEST(EmissionXyzTable, NonSmoothSpectraMeetToleranceOrFallBack) {
  const double tolerance = 1e-5;
  const Spectrum line = Spectrum::tabulated({540, 550, 560}, {0.0, 1.0, 0.0}, Extension::Zero);
  const Spectrum ramp = Spectrum::tabulated({400, 500, 600, 700}, {0.0, 8.0, 15.6, 18.4},
                                            Extension::Clamp);
  for (const Spectrum* s : {&line, &ramp}) {
    const EmissionXyzTable table(*s, 0.5, 2.0, 1.0 / 128.0, tolerance);
    EXPECT_LE(table.max_error(), tolerance);
    Eigen::Vector3d peak = Eigen::Vector3d::Zero();
    for (double d = 0.5; d <= 2.0; d += 0.01) peak = peak.cwiseMax(shifted_cmf_integral(*s, d));
    for (double d = 0.5; d < 2.0; d += 0.00737) {
      const Eigen::Vector3d exact = shifted_cmf_integral(*s, d);
      const double scale = std::max(exact.cwiseAbs().maxCoeff(), 1e-9 * peak.maxCoeff());
      // 10x headroom over the midpoint-measured tolerance, as above.
      EXPECT_LE((table.shifted_integral(d) - exact).cwiseAbs().maxCoeff(), 10 * tolerance * scale)
          << d;
    }
  }
  // Outside its range a table computes exactly.
  const EmissionXyzTable table(ramp, 0.5, 2.0);
  EXPECT_FALSE(table.contains(0.4));
  EXPECT_EQ(table.shifted_integral(0.4), shifted_cmf_integral(ramp, 0.4));
  // The line at 550 nm leaves the window (830 nm) at D = 1.48: exactly zero beyond.
  EXPECT_EQ(shifted_cmf_integral(line, 1.6).norm(), 0.0);
}

TEST(EmissionXyzTable, TabulatedQuadratureIsExactForPiecewiseLinear) {
  // A linear spectrum E = a + b lambda (Clamp over a wide table) against the CMF moments,
  // computed independently by 1e-4 nm midpoint sums (error ~1e-9 relative).
  const Spectrum lin = Spectrum::tabulated({100.0, 3000.0}, {1.0, 30.0}, Extension::Clamp);
  const double d = 0.83;
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  const double h = 1e-4;
  for (double nm = cie_min_nm + 0.5 * h; nm < cie_max_nm; nm += h) {
    expected += h * lin(nm / d) * cie_xyz_bar(nm);
  }
  EXPECT_LT(colour_err(shifted_cmf_integral(lin, d), expected), 1e-8);
}

TEST(EmissionXyzTable, TabulatedClosedFormMatchesMidpointSumsWithJumps) {
  // Extension::Zero makes E jump to 0 at its ends (the ramp's 700 nm end lands inside the
  // window at D = 0.7 and 1), and a narrow line has kinks between CMF nodes. Reference: 1e-4 nm
  // midpoint sums of E(l / D) bar(l) (error ~1e-8 relative: O(h) at each jump, O(h^2) elsewhere).
  const Spectrum ramp = Spectrum::tabulated({400, 500, 600, 700}, {0.0, 8.0, 15.6, 18.4},
                                            Extension::Zero);
  const Spectrum line = Spectrum::tabulated({549.6, 550.1, 550.35}, {0.0, 1.0, 0.0}, Extension::Zero);
  for (const Spectrum* s : {&ramp, &line})
    for (double d : {0.7, 1.0, 1.31}) {
      Eigen::Vector3d expected = Eigen::Vector3d::Zero();
      const double h = 1e-4;
      for (double nm = cie_min_nm + 0.5 * h; nm < cie_max_nm; nm += h)
        expected += h * (*s)(nm / d) * cie_xyz_bar(nm);
      EXPECT_LT(colour_err(shifted_cmf_integral(*s, d), expected), 1e-7) << d;
    }
}

TEST(EmissionXyzTable, UniformSpectrumIsShiftInvariant) {
  const Spectrum flat = Spectrum::uniform(2.5);
  const EmissionXyzTable table(flat, 0.1, 10.0);
  const Eigen::Vector3d expected = 2.5 * cie_cumulative(cie_max_nm);
  for (double d : {0.1, 0.33, 1.0, 7.7, 10.0}) {
    EXPECT_LT(colour_err(table.shifted_integral(d), expected), 1e-13);  // Gauss rule exact here
  }
  EXPECT_LT(colour_err(table.unshifted_integral(), expected), 1e-13);
}

}  // namespace
}  // namespace relrad
