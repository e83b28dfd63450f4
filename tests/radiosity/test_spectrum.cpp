// Spectrum: Planck's law, exact integrals of tables, blackbody integrals, the sRGB fit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "radiosity/cie.hpp"
#include "radiosity/spectrum.hpp"

namespace relrad {
namespace {

// CODATA 2018 Stefan-Boltzmann constant, given to 10 digits (relative rounding 1e-10).
constexpr double stefan_boltzmann = 5.670374419e-8;  // W m^-2 K^-4
// CODATA 2018 Wien wavelength displacement constant b = lambda_max T, 10 digits.
constexpr double wien_b_nm_k = 2.897771955e6;

/// Composite Simpson in u = ln(lambda): an independent reference for smooth spectra.
/// Error ~ (du)^4 times the fourth u-derivative; with 2e4 intervals over a factor 400 in
/// wavelength du = 3e-4, so the relative error is ~1e-14, far below the 1e-9 being tested.
double simpson_log(const Spectrum& s, double lo, double hi, int n = 20000) {
  const double a = std::log(lo), h = (std::log(hi) - a) / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double l = std::exp(a + i * h);
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * s(l) * l;
  }
  return sum * h / 3.0;
}

TEST(Planck, TabulatedValues) {
  // Reference values of 2 h c^2 / lambda^5 / (exp(h c / (lambda k T)) - 1) in W m^-2 sr^-1 nm^-1,
  // evaluated with 30-digit decimal arithmetic from the exact SI constants (h, c, k_B of the
  // 2019 SI), independently of this code. 1e-10: the double-precision evaluation of the exp.
  struct Row { double kelvin, nm, radiance; };
  const Row rows[] = {{300.0, 10000.0, 9.924033330071e-03},  // room temperature, thermal IR
                      {2856.0, 560.0, 2.680081428385e+02},   // CIE illuminant A temperature
                      {5762.0, 500.0, 2.601095750519e+04},   // the seed paper's sun
                      {6504.0, 450.0, 4.765674675516e+04},   // near D65's correlated temperature
                      {10000.0, 300.0, 4.083964333362e+05}};
  for (const Row& r : rows)
    EXPECT_NEAR(planck_radiance(r.nm, r.kelvin) / r.radiance, 1.0, 1e-10) << r.kelvin << " K";
}

TEST(Planck, StefanBoltzmannTotal) {
  for (double t : {300.0, 3000.0, 5762.0, 10000.0}) {
    // pi L = sigma T^4. [1 nm, 1e9 nm] misses < 1e-15 of the total at these temperatures.
    const double total = Spectrum::blackbody(t).integral(1.0, 1e9);
    EXPECT_NEAR(total / (stefan_boltzmann * t * t * t * t / std::numbers::pi), 1.0, 1e-9) << t;
  }
}

TEST(Planck, WienPeakAndRayleighJeans) {
  for (double t : {3000.0, 5762.0, 10000.0}) {
    const Spectrum bb = Spectrum::blackbody(t);
    const double peak_nm = wien_b_nm_k / t;
    // max_value is the peak; the CODATA b has 10 digits, and the peak is flat to second order.
    EXPECT_NEAR(bb.max_value() / bb(peak_nm), 1.0, 1e-12);
    EXPECT_LT(bb(peak_nm * 1.001), bb.max_value());
    EXPECT_LT(bb(peak_nm * 0.999), bb.max_value());
    EXPECT_EQ(bb.min_value(), 0.0);
    // Rayleigh-Jeans 2 c k T / lambda^4 (per m, then per nm) at long wavelengths; the relative
    // deviation of Planck from it is x/2 to first order in x = hc / (lambda k T).
    const double l = 1e7, lm = l * 1e-9;
    const double rj = 2.0 * 299792458.0 * 1.380649e-23 * t / (lm * lm * lm * lm) * 1e-9;
    const double x = 6.62607015e-34 * 299792458.0 / (lm * 1.380649e-23 * t);
    EXPECT_NEAR(bb(l) / rj, 1.0 - x / 2.0, x * x);
  }
  EXPECT_EQ(planck_radiance(0.0, 5000.0), 0.0);
  EXPECT_EQ(planck_radiance(500.0, 0.0), 0.0);
  // Deep Wien tail underflows to 0 rather than NaN.
  EXPECT_EQ(planck_radiance(1.0, 300.0), 0.0);
}

TEST(Planck, IntegralWideRangesMatchQuadrature) {
  // The spans the 0.99c grid needs (27-11000 nm, physics.md) and parts of it.
  const double ranges[][2] = {
      {27.0, 11000.0}, {27.0, 360.0}, {830.0, 11000.0}, {87.0, 3400.0}, {499.0, 501.0}};
  for (double t : {3000.0, 5762.0, 10000.0})
    for (const auto& r : ranges) {
      const Spectrum bb = Spectrum::blackbody(t, 2.5);
      EXPECT_NEAR(bb.integral(r[0], r[1]) / simpson_log(bb, r[0], r[1]), 1.0, 1e-9)
          << t << " " << r[0];
    }
}

TEST(Planck, IntegralNarrowAndAdditive) {
  const Spectrum bb = Spectrum::blackbody(5762.0);
  // 1 pm wide: midpoint rule error is h^2 L'' / 24 ~ 1e-13 relative.
  EXPECT_NEAR(bb.integral(500.0, 500.001) / (bb(500.0005) * 0.001), 1.0, 1e-9);
  // Sum over pieces equals the whole; each piece's error is < 1e-9 relative of itself.
  double sum = 0.0, lo = 50.0;
  for (int i = 0; i < 300; ++i) {
    const double hi = lo * 1.02;
    sum += bb.integral(lo, hi);
    lo = hi;
  }
  EXPECT_NEAR(sum / bb.integral(50.0, lo), 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(bb.integral(700.0, 400.0), -bb.integral(400.0, 700.0));
  EXPECT_NEAR(bb.average(400.0, 700.0) * 300.0 / bb.integral(400.0, 700.0), 1.0, 1e-15);
}

TEST(Tabulated, EvaluationAndExtensions) {
  const std::vector<double> nm{400, 500, 700}, v{1, 3, 2};
  const Spectrum clamp = Spectrum::tabulated(nm, v, Extension::Clamp);
  const Spectrum zero = Spectrum::tabulated(nm, v, Extension::Zero);
  const Spectrum error = Spectrum::tabulated(nm, v, Extension::Error);
  EXPECT_DOUBLE_EQ(clamp(450.0), 2.0);
  EXPECT_DOUBLE_EQ(clamp(600.0), 2.5);
  EXPECT_DOUBLE_EQ(clamp(700.0), 2.0);
  EXPECT_DOUBLE_EQ(clamp(300.0), 1.0);
  EXPECT_DOUBLE_EQ(clamp(900.0), 2.0);
  EXPECT_DOUBLE_EQ(zero(300.0), 0.0);
  EXPECT_DOUBLE_EQ(zero(900.0), 0.0);
  EXPECT_DOUBLE_EQ(zero(400.0), 1.0);
  EXPECT_DOUBLE_EQ(error(300.0), 1.0);  // documented: evaluates like clamp
  EXPECT_EQ(clamp.min_value(), 1.0);
  EXPECT_EQ(clamp.max_value(), 3.0);
  EXPECT_EQ(clamp.data_min_nm(), 400.0);
  EXPECT_EQ(clamp.data_max_nm(), 700.0);
  EXPECT_FALSE(clamp.analytic());
}

TEST(Tabulated, IntegralIsExactTrapezoid) {
  const std::vector<double> nm{400, 500, 700}, v{1, 3, 2};
  const Spectrum clamp = Spectrum::tabulated(nm, v, Extension::Clamp);
  const Spectrum zero = Spectrum::tabulated(nm, v, Extension::Zero);
  // Trapezoids by hand: 100 (1+3)/2 + 200 (3+2)/2 = 700; tolerance is rounding only.
  EXPECT_NEAR(clamp.integral(400, 700), 700.0, 1e-12);
  EXPECT_NEAR(clamp.integral(450, 600), 50 * (2 + 3) / 2.0 + 100 * (3 + 2.5) / 2.0, 1e-12);
  EXPECT_NEAR(clamp.integral(300, 800), 700.0 + 100 * 1.0 + 100 * 2.0, 1e-12);
  EXPECT_NEAR(zero.integral(300, 800), 700.0, 1e-12);
  EXPECT_NEAR(zero.integral(100, 350), 0.0, 1e-12);
  EXPECT_NEAR(clamp.integral(100, 350), 250.0, 1e-12);
  EXPECT_NEAR(clamp.integral(710, 720), 20.0, 1e-12);
  EXPECT_NEAR(clamp.integral(401, 401.5), 0.5 * clamp(401.25), 1e-12);
  EXPECT_NEAR(clamp.average(300, 800), 1000.0 / 500.0, 1e-12);
  // One sample: a constant within clamp, nothing (a point) with zero.
  const Spectrum one = Spectrum::tabulated({550}, {5}, Extension::Clamp);
  EXPECT_NEAR(one.integral(1, 11), 50.0, 1e-12);
  EXPECT_NEAR(one.integral(500, 600), 500.0, 1e-12);
  EXPECT_DOUBLE_EQ(one(123.0), 5.0);
  EXPECT_EQ(Spectrum::tabulated({550}, {5}, Extension::Zero).integral(500, 600), 0.0);
}

TEST(Tabulated, RejectsBadTables) {
  EXPECT_THROW(Spectrum::tabulated({}, {}, Extension::Clamp), std::invalid_argument);
  EXPECT_THROW(Spectrum::tabulated({400, 400}, {1, 2}, Extension::Clamp), std::invalid_argument);
  EXPECT_THROW(Spectrum::tabulated({400, 500}, {1}, Extension::Clamp), std::invalid_argument);
  EXPECT_THROW(Spectrum::blackbody(0.0), std::invalid_argument);
}

TEST(Spectrum, UniformScaledAndDescribe) {
  const Spectrum u = Spectrum::uniform(0.25);
  EXPECT_DOUBLE_EQ(u.integral(100, 900), 200.0);
  EXPECT_TRUE(u.analytic());
  EXPECT_TRUE(std::isinf(u.data_min_nm()));
  std::vector<double> nm, v;
  for (int i = 0; i < 76; ++i) {
    nm.push_back(400.0 + 4 * i);
    v.push_back(0.5 + 0.001 * i);
  }
  const Spectrum tab = Spectrum::tabulated(nm, v, Extension::Clamp);
  EXPECT_EQ(tab.describe(), "tabulated 400-700 nm, 76 samples, extend=clamp");
  EXPECT_EQ(Spectrum::blackbody(5762.0).describe(), "blackbody 5762 K x 1 (analytic)");
  EXPECT_NE(Spectrum::srgb(0.2, 0.4, 0.6, Extension::Zero).describe().find("extend=zero"),
            std::string::npos);
  const Spectrum samples[] = {u, tab, Spectrum::blackbody(4000.0, 3.0),
                              Spectrum::srgb(0.7, 0.3, 0.2, Extension::Clamp)};
  for (const Spectrum& s : samples) {
    const Spectrum t = s.scaled(2.5);
    EXPECT_NEAR(t.integral(300, 900) / s.integral(300, 900), 2.5, 1e-12) << s.describe();
    EXPECT_NEAR(t(555.0) / s(555.0), 2.5, 1e-12) << s.describe();
  }
}

/// White-balanced colour under E, the definition the fit works to, computed with spectrum_xyz.
Eigen::Vector3d colour_under_e(const Spectrum& s) {
  static const Eigen::Vector3d white = xyz_to_linear_srgb(spectrum_xyz(Spectrum::uniform(1.0)));
  return xyz_to_linear_srgb(spectrum_xyz(s)).cwiseQuotient(white);
}

TEST(Srgb, GreyIsExactConstant) {
  for (double g : {0.0, 0.18, 0.5, 1.0}) {
    const Spectrum s = Spectrum::srgb(g, g, g, Extension::Clamp);
    for (double l : {360.0, 500.0, 830.0, 1200.0}) EXPECT_EQ(s(l), g);
    EXPECT_EQ(s.min_value(), g);
    EXPECT_EQ(s.max_value(), g);
    EXPECT_NEAR((colour_under_e(s) - Eigen::Vector3d::Constant(g)).norm(), 0.0, 1e-12);
  }
}

TEST(Srgb, RoundTripAndBounds) {
  // Interior colours of the cube, from dark to light, saturated to nearly grey, and corners
  // (reachable: the sRGB matching functions have negative lobes, so 0 needs no zero reflectance).
  const double colours[][3] = {{0.8, 0.2, 0.1},  {0.2, 0.6, 0.3}, {0.1, 0.2, 0.7},
                               {0.5, 0.5, 0.2},  {0.9, 0.9, 0.8}, {0.05, 0.04, 0.06},
                               {0.3, 0.3, 0.31}, {0.6, 0.1, 0.6}, {0.001, 0.002, 0.0015},
                               {1, 0, 0},        {0, 1, 0},       {0, 0, 1},
                               {1, 1, 0}};
  for (const auto& c : colours) {
    const Spectrum s = Spectrum::srgb(c[0], c[1], c[2], Extension::Clamp);
    const Eigen::Vector3d got = colour_under_e(s);
    // The fit stops at a residual of 1e-13 under the quadrature spectrum_xyz also uses, so only
    // rounding in the 1880-node sums separates the two; 1e-9 is far inside the 1e-3 (a quarter
    // of an 8-bit step of linear values) a renderer would need.
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(got[k], c[k], 1e-9) << c[0] << " " << c[1] << " " << c[2];
    EXPECT_GE(s.min_value(), 0.0);
    EXPECT_LE(s.max_value(), 1.0);
    for (double l = 360.0; l <= 830.0; l += 1.0) {
      ASSERT_GE(s(l), 0.0);
      ASSERT_LE(s(l), 1.0);
    }
    // The stored coefficients rebuild the same spectrum.
    const Spectrum r =
        Spectrum::srgb_from_coefficients(s.coefficients(), s.rgb(), Extension::Clamp);
    EXPECT_EQ(r(512.3), s(512.3));
  }
}

TEST(Srgb, ExtensionAndEdgeCases) {
  const Spectrum clamp = Spectrum::srgb(0.7, 0.3, 0.2, Extension::Clamp);
  const Spectrum zero = Spectrum::srgb(0.7, 0.3, 0.2, Extension::Zero);
  EXPECT_EQ(clamp(200.0), clamp(360.0));
  EXPECT_EQ(clamp(2000.0), clamp(830.0));
  EXPECT_EQ(zero(200.0), 0.0);
  EXPECT_EQ(zero(2000.0), 0.0);
  EXPECT_NEAR(clamp.integral(100.0, 360.0), 260.0 * clamp(360.0), 1e-9);
  EXPECT_NEAR(zero.integral(100.0, 2000.0), zero.integral(360.0, 830.0), 1e-9);
  // Adaptive quadrature against the independent log-Simpson reference (its error ~1e-14).
  EXPECT_NEAR(clamp.integral(360.0, 830.0) / simpson_log(clamp, 360.0, 830.0), 1.0, 1e-9);
  // Out-of-range input (the caller's error): clamped to [0, 1], no crash, a bounded reflectance.
  const double edges[][3] = {
      {1.5, -0.2, 0.3}, {2.0, 2.0, 2.0}, {std::nan(""), 0.5, 0.5}, {-1.0, -1.0, 0.0}};
  for (const auto& c : edges) {
    const Spectrum s = Spectrum::srgb(c[0], c[1], c[2], Extension::Clamp);
    EXPECT_GE(s.min_value(), 0.0);
    EXPECT_LE(s.max_value(), 1.0);
    EXPECT_TRUE(std::isfinite(s.integral(360.0, 830.0)));
  }
}

}  // namespace
}  // namespace relrad
