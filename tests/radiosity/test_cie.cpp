// CIE 1931 tables, their cumulative integrals, XYZ of spectra and the sRGB matrices.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "radiosity/cie.hpp"
#include "radiosity/spectrum.hpp"

namespace relrad {
namespace {

std::vector<std::array<double, 4>> read_cie_csv() {
  std::ifstream in(std::string(RELRAD_SOURCE_DIR) + "/radiosity/data/cie1931_2deg_1nm.csv");
  std::vector<std::array<double, 4>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::array<double, 4> r{};
    std::stringstream ss(line);
    std::string cell;
    for (int k = 0; k < 4 && std::getline(ss, cell, ','); ++k) r[k] = std::stod(cell);
    rows.push_back(r);
  }
  return rows;
}

Eigen::Vector2d chromaticity(const Eigen::Vector3d& xyz) { return xyz.head<2>() / xyz.sum(); }

TEST(Cie, TableMatchesCsv) {
  const auto rows = read_cie_csv();
  ASSERT_EQ(rows.size(), 471u);
  for (const auto& r : rows) {
    const Eigen::Vector3d b = cie_xyz_bar(r[0]);
    EXPECT_EQ(b.x(), r[1]);
    EXPECT_EQ(b.y(), r[2]);
    EXPECT_EQ(b.z(), r[3]);
  }
  EXPECT_EQ(cie_xyz_bar(359.9).norm(), 0.0);
  EXPECT_EQ(cie_xyz_bar(830.1).norm(), 0.0);
  // Linear between samples.
  EXPECT_NEAR(
      (cie_xyz_bar(555.25) - (0.75 * cie_xyz_bar(555.0) + 0.25 * cie_xyz_bar(556.0))).norm(), 0.0,
      1e-15);
}

TEST(Cie, CumulativeIntegral) {
  // physics.md: integral of ybar over the table is 106.857 nm (3 decimals: +-5e-4).
  EXPECT_NEAR(cie_cumulative(cie_max_nm).y(), 106.857, 5e-4);
  EXPECT_EQ(cie_cumulative(cie_min_nm).norm(), 0.0);
  EXPECT_EQ(cie_cumulative(100.0).norm(), 0.0);
  EXPECT_EQ(cie_cumulative(2000.0), cie_cumulative(cie_max_nm));
  // Inside a 1 nm piece C is quadratic, so the central difference gives bar exactly (rounding).
  for (double l : {400.3, 555.5, 700.9}) {
    const double h = 0.05;
    const Eigen::Vector3d d = (cie_cumulative(l + h) - cie_cumulative(l - h)) / (2 * h);
    EXPECT_NEAR((d - cie_xyz_bar(l)).norm(), 0.0, 1e-10) << l;
  }
  // Against a fine trapezoid sum (error h^2/12 |bar''| integrated: bar is piecewise linear and
  // the 0.001 nm steps fall on the knots, so only rounding remains).
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const double h = 0.001;
  for (int i = 0; i < 250000; ++i)
    sum += 0.5 * h * (cie_xyz_bar(380.0 + i * h) + cie_xyz_bar(380.0 + (i + 1) * h));
  EXPECT_NEAR((sum - (cie_cumulative(630.0) - cie_cumulative(380.0))).norm(), 0.0, 1e-9);
}

TEST(Cie, FirstMomentMatchesMidpointSums) {
  // Midpoint sums of lambda bar(lambda) at 0.001 nm steps that fall on the 1 nm knots: the
  // integrand is quadratic per piece, so the rule errs by h^2/24 |f''| per nm, ~1e-9 relative.
  for (double end : {412.25, 555.5, 700.9, cie_max_nm}) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const double h = 1e-3;
    const long steps = std::lround((end - cie_min_nm) / h);
    for (long k = 0; k < steps; ++k) {
      const double l = cie_min_nm + (k + 0.5) * h;
      sum += h * l * cie_xyz_bar(l);
    }
    EXPECT_LT((cie_first_moment(end) - sum).norm() / sum.norm(), 1e-8) << end;
  }
  EXPECT_EQ(cie_first_moment(100.0).norm(), 0.0);
  EXPECT_EQ(cie_first_moment(2000.0), cie_first_moment(cie_max_nm));
}

TEST(Cie, SrgbMatrices) {
  // D65 white is (1, 1, 1); the Y row is the standard's 0.2126 0.7152 0.0722 (4 digits: 5e-5).
  const Eigen::Vector3d white = linear_srgb_to_xyz(Eigen::Vector3d::Ones());
  EXPECT_NEAR(white.y(), 1.0, 1e-14);
  EXPECT_NEAR(chromaticity(white).x(), 0.3127, 1e-12);
  EXPECT_NEAR(chromaticity(white).y(), 0.3290, 1e-12);
  EXPECT_NEAR(linear_srgb_to_xyz({1, 0, 0}).y(), 0.2126, 5e-5);
  EXPECT_NEAR(linear_srgb_to_xyz({0, 1, 0}).y(), 0.7152, 5e-5);
  EXPECT_NEAR(linear_srgb_to_xyz({0, 0, 1}).y(), 0.0722, 5e-5);
  EXPECT_NEAR(xyz_to_linear_srgb(Eigen::Vector3d(0.9505, 1.0, 1.0890)).x(), 1.0, 2e-4);
  const Eigen::Vector3d c(0.3, 0.5, 0.7);
  EXPECT_NEAR((xyz_to_linear_srgb(linear_srgb_to_xyz(c)) - c).norm(), 0.0, 1e-14);
}

TEST(Cie, UniformAndTabulatedXyzAreExact) {
  const Eigen::Vector3d total = cie_cumulative(cie_max_nm);
  EXPECT_NEAR((spectrum_xyz(Spectrum::uniform(2.0)) - 2.0 * luminous_efficacy * total).norm(), 0.0,
              1e-9);
  EXPECT_NEAR(spectrum_luminance(Spectrum::uniform(1.0)), luminous_efficacy * total.y(), 1e-9);
  // A flat table with Zero outside 500-600 is the CMF integral over 500-600 exactly.
  const Spectrum box = Spectrum::tabulated({500, 600}, {1, 1}, Extension::Zero);
  const Eigen::Vector3d want = luminous_efficacy * (cie_cumulative(600) - cie_cumulative(500));
  EXPECT_NEAR((spectrum_xyz(box) - want).norm() / want.norm(), 0.0, 1e-13);
  // Knots off the 1 nm grid: against a 0.0005 nm midpoint sum (product of two linears per
  // piece, midpoint error h^2/24 |f''| ~ 1e-8 of the total).
  const Spectrum tab =
      Spectrum::tabulated({402.3, 455.55, 560.1, 690.7}, {0.2, 0.9, 0.4, 0.7}, Extension::Clamp);
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  const double h = 0.0005;
  for (double l = 360.0 + h / 2; l < 830.0; l += h) ref += h * tab(l) * cie_xyz_bar(l);
  EXPECT_NEAR(
      (spectrum_xyz(tab) - luminous_efficacy * ref).norm() / (luminous_efficacy * ref.norm()), 0.0,
      1e-7);
}

TEST(Cie, BlackbodyXyzAndPlanckianLocus) {
  // Fine trapezoid in 0.01 nm: error ~ h^2/12 of the curvature of L bar, relative < 1e-7.
  const Spectrum bb = Spectrum::blackbody(5762.0);
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  const double h = 0.01;
  for (int i = 0; i < 47000; ++i) {
    const double a = 360.0 + i * h, b = a + h;
    ref += 0.5 * h * (bb(a) * cie_xyz_bar(a) + bb(b) * cie_xyz_bar(b));
  }
  EXPECT_NEAR(
      (spectrum_xyz(bb) - luminous_efficacy * ref).norm() / (luminous_efficacy * ref.norm()), 0.0,
      1e-7);
  // CIE illuminant A (CIE 15:2004): Planck's law with c2 = 1.435e-2 m K at 2848 K, i.e.
  // 2848 * c2_now / 1.435e-2 = 2855.5 K with today's c2; chromaticity (0.44757, 0.40745)
  // (1e-4 covers the 1 nm vs 5 nm tabulation of the CMFs).
  const double c2 = 6.62607015e-34 * 299792458.0 / 1.380649e-23;
  const Eigen::Vector2d a = chromaticity(spectrum_xyz(Spectrum::blackbody(2848.0 * c2 / 1.435e-2)));
  EXPECT_NEAR(a.x(), 0.44757, 1e-4);
  EXPECT_NEAR(a.y(), 0.40745, 1e-4);
  // Luminance scales with the spectrum (io scales blackbodies to a target luminance this way).
  const double y1 = spectrum_luminance(bb);
  EXPECT_NEAR(spectrum_luminance(bb.scaled(100.0 / y1)), 100.0, 1e-10);
}

TEST(Cie, QuadratureIntegratesTheTables) {
  // Sum of the node weights is the CMF integral; the rule is exact for linear x linear.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const CieNode& n : cie_quadrature()) sum += n.weight;
  EXPECT_NEAR((sum - cie_cumulative(cie_max_nm)).norm(), 0.0, 1e-11);
  EXPECT_EQ(cie_quadrature().size(), 4u * 470u);
}

}  // namespace
}  // namespace relrad
