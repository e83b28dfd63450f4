// Observed radiance: the transformation of radiance (Weiskopf et al. 1999, Eq. 14-15), exact
// binned colour, view modes, range checks.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "radiosity/cie.hpp"
#include "radiosity/spectrum.hpp"
#include "radiosity/wavelength_grid.hpp"
#include "view/aberration.hpp"
#include "view/lorentz.hpp"
#include "view/observed_radiance.hpp"

namespace relrad {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
constexpr std::array<ViewMode, 5> all_modes{ViewMode::Full, ViewMode::Geometry, ViewMode::Doppler,
                                            ViewMode::Searchlight, ViewMode::Chang1996};

std::vector<double> random_bins(const WavelengthGrid& grid, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> v(grid.bins());
  for (double& x : v) x = u(rng);
  return v;
}

Eigen::Vector3d cum(double nm) { return cie_cumulative(std::clamp(nm, cie_min_nm, cie_max_nm)); }

double rel_diff(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// Directions of the blackbody test: head-on, 90 deg in S', 90 deg in S, oblique, behind.
std::vector<double> dopplers_for(double beta) {
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  const Aberration ab(beta * n);
  const Eigen::Vector3d side = Eigen::Vector3d::UnitY();
  return {ab.doppler_for_view(n), ab.doppler_for_view(side),
          ab.doppler_for_view(ab.view_to_observer(side)),
          ab.doppler_for_view(std::cos(35 * deg) * n + std::sin(35 * deg) * side),
          ab.doppler_for_view(std::cos(140 * deg) * n + std::sin(140 * deg) * side)};
}

TEST(ObservedRadiance, ModeNamesRoundTrip) {
  for (ViewMode m : all_modes) EXPECT_EQ(parse_view_mode(to_string(m)), m);
  EXPECT_FALSE(parse_view_mode("relativistic").has_value());
}

TEST(ObservedRadiance, SpectralRadiancePerFrequencyOverNuCubedIsInvariant) {
  // L_nu = L_lambda lambda^2 / c, nu = c / lambda; corresponding frequencies nu' = nu / D.
  const Spectrum e = Spectrum::tabulated({300, 500, 700, 2000}, {1.0, 3.0, 0.5, 2.0},
                                         Extension::Clamp);
  const ObservedRadiance obs(WavelengthGrid::for_max_beta(0.9), ViewMode::Full);
  const RayRadiance ray{{}, &e, nullptr};
  for (double d : {0.3, 0.8, 1.0, 2.5}) {
    for (double lp : {380.0, 455.5, 600.0, 810.0}) {
      const double l = lp / d;
      const double invariant_scene = e(l) * l * l / std::pow(1.0 / l, 3);
      const double invariant_obs = obs.spectral(ray, d, lp) * lp * lp / std::pow(1.0 / lp, 3);
      EXPECT_NEAR(invariant_obs / invariant_scene, 1.0, 1e-13);  // rounding of pow and products
    }
  }
}

TEST(ObservedRadiance, BlackbodyStaysBlackbodyAtTemperatureOverD) {
  const double t = 5000.0;
  const Spectrum bb = Spectrum::blackbody(t);
  const ObservedRadiance obs(WavelengthGrid::for_max_beta(0.9), ViewMode::Full);
  const RayRadiance ray{{}, &bb, nullptr};
  for (double beta : {0.5, 0.9}) {
    const EmissionXyzTable table(bb, doppler_min(beta), 1.0 / doppler_min(beta));
    for (double d : dopplers_for(beta)) {
      for (double lp = 360.0; lp <= 830.0; lp += 2.5) {
        // An identity: D^-5 Planck(l'/D, T) = Planck(l', T/D); the exponent hc/(l k T) <= 40
        // amplifies rounding to ~1e-14.
        EXPECT_NEAR(obs.spectral(ray, d, lp) / planck_radiance(lp, t / d), 1.0, 1e-12);
      }
      // Same Gauss-Legendre rule as spectrum_xyz (both < 1e-10 relative).
      EXPECT_LT(rel_diff(obs.emission_xyz(bb, d), spectrum_xyz(Spectrum::blackbody(t / d))), 1e-10)
          << beta << " " << d;
      // Through the per-emitter cache: its documented error (<= 2.5e-9 at midpoints, 10x headroom).
      EXPECT_LT(rel_diff(obs.emission_xyz(bb, d, &table), spectrum_xyz(Spectrum::blackbody(t / d))),
                2.5e-8);
      // Eq. 15: D^-4 sigma T^4 / pi = sigma (T/D)^4 / pi.
      EXPECT_NEAR(obs.total(ray, d) / obs.emission_total(Spectrum::blackbody(t / d)), 1.0, 1e-14);
    }
  }
}

TEST(ObservedRadiance, BlackbodyTotalIsStefanBoltzmann) {
  const ObservedRadiance obs(WavelengthGrid::for_max_beta(0.5));
  const Spectrum bb = Spectrum::blackbody(3000.0, 2.0);
  // Planck beyond [50 nm, 1e6 nm] at 3000 K: the Wien side is ~e^-96; the Rayleigh-Jeans tail
  // 2 c k T / (3 l0^3) (l0 in m) is added back, itself accurate to hc / (2 l0 k T) ~ 0.2%.
  // What remains is Spectrum::integral's stated quadrature error, < 1e-9 relative.
  const double k_b = 1.380649e-23, l0 = 1e-3;
  const double tail = 2.0 * 2.0 * speed_of_light * k_b * 3000.0 / (3.0 * l0 * l0 * l0);
  EXPECT_NEAR(obs.emission_total(bb) / (bb.integral(50.0, 1e6) + tail), 1.0, 1e-9);
}

TEST(ObservedRadiance, FullOverChangTotalIsDMinusThree) {
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.9);
  const ObservedRadiance full(grid, ViewMode::Full), chang(grid, ViewMode::Chang1996);
  const std::vector<double> bins = random_bins(grid, 11);
  const Spectrum bb = Spectrum::blackbody(4000.0);
  const RayRadiance ray{bins, &bb, nullptr};
  for (double d : {0.25, 0.6, 1.0, 1.7, 4.0}) {
    EXPECT_NEAR(full.total(ray, d) / chang.total(ray, d), std::pow(d, -3.0), 1e-14 * std::pow(d, -3));
  }
}

TEST(ObservedRadiance, ModeLaws) {
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.9);
  const Spectrum bb = Spectrum::blackbody(6000.0);
  const RayRadiance ray{{}, &bb, nullptr};
  const double d = 0.55, lp = 520.0;
  auto spectral = [&](ViewMode m) { return ObservedRadiance(grid, m).spectral(ray, d, lp); };
  auto total = [&](ViewMode m) { return ObservedRadiance(grid, m).total(ray, d); };
  const double l_total = ObservedRadiance(grid).emission_total(bb);
  EXPECT_DOUBLE_EQ(spectral(ViewMode::Full), std::pow(d, -5) * bb(lp / d));
  EXPECT_DOUBLE_EQ(spectral(ViewMode::Geometry), bb(lp));
  EXPECT_DOUBLE_EQ(spectral(ViewMode::Doppler), bb(lp / d));
  EXPECT_DOUBLE_EQ(spectral(ViewMode::Searchlight), std::pow(d, -4) * bb(lp));
  EXPECT_DOUBLE_EQ(spectral(ViewMode::Chang1996), bb(lp / d) / d);
  EXPECT_DOUBLE_EQ(total(ViewMode::Full), std::pow(d, -4) * l_total);
  EXPECT_DOUBLE_EQ(total(ViewMode::Geometry), l_total);
  EXPECT_DOUBLE_EQ(total(ViewMode::Doppler), l_total);
  EXPECT_DOUBLE_EQ(total(ViewMode::Searchlight), std::pow(d, -4) * l_total);
  EXPECT_DOUBLE_EQ(total(ViewMode::Chang1996), l_total / d);
  // Geometry and searchlight see the scene-frame colour; searchlight scaled by D^-4.
  const Eigen::Vector3d rest = ObservedRadiance(grid, ViewMode::Geometry).emission_xyz(bb, d);
  EXPECT_LT(rel_diff(rest, spectrum_xyz(bb)), 1e-13);
  EXPECT_LT(rel_diff(ObservedRadiance(grid, ViewMode::Searchlight).emission_xyz(bb, d),
                     std::pow(d, -4) * rest), 1e-13);
}

TEST(ObservedRadiance, AtRestAllModesAgree) {
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.5);
  const std::vector<double> bins = random_bins(grid, 12);
  const Spectrum bb = Spectrum::blackbody(2700.0, 1e-3);
  const RayRadiance ray{bins, &bb, nullptr};
  const ObservedRadiance ref(grid, ViewMode::Geometry);
  const double d = Aberration().doppler_for_view(Eigen::Vector3d::UnitZ());
  for (ViewMode m : all_modes) {
    const ObservedRadiance obs(grid, m);
    EXPECT_EQ(obs.xyz(ray, d), ref.xyz(ray, d)) << to_string(m);
    EXPECT_EQ(obs.total(ray, d), ref.total(ray, d)) << to_string(m);
    for (double lp : {361.0, 555.0, 829.0}) EXPECT_EQ(obs.spectral(ray, d, lp), ref.spectral(ray, d, lp));
  }
}

TEST(ObservedRadiance, BinnedColourAtRestIsTheCumulativeSum) {
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.7);
  const std::vector<double> bins = random_bins(grid, 13);
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  for (int i = 0; i < grid.bins(); ++i) {
    expected += bins[i] * (cum(grid.upper_nm(i)) - cum(grid.lower_nm(i)));
  }
  expected *= luminous_efficacy;
  const Eigen::Vector3d got = ObservedRadiance(grid).reflected_xyz(bins, 1.0);
  EXPECT_LT(rel_diff(got, expected), 1e-14);  // same sum, reassociated
}

TEST(ObservedRadiance, BinnedColourIsExactUnderShift) {
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.9);
  const ObservedRadiance obs(grid, ViewMode::Full);
  // A flat spectrum stays flat: 683 D^-5 a integral(cmf), for any D, exactly.
  const std::vector<double> flat(grid.bins(), 0.37);
  for (double d : {0.25, 0.7, 1.3, 4.2}) {
    const Eigen::Vector3d expected = luminous_efficacy * std::pow(d, -5) * 0.37 * cum(cie_max_nm);
    EXPECT_LT(rel_diff(obs.reflected_xyz(flat, d), expected), 1e-13);
  }
  // One lit bin: its observed image is [D e_i, D e_i+1).
  const int bin = grid.bin_of(600.0);
  std::vector<double> one(grid.bins(), 0.0);
  one[bin] = 2.0;
  const double d = 0.8;
  const Eigen::Vector3d expected = luminous_efficacy * std::pow(d, -5) * 2.0 *
                                   (cum(d * grid.upper_nm(bin)) - cum(d * grid.lower_nm(bin)));
  EXPECT_LT(rel_diff(obs.reflected_xyz(one, d), expected), 1e-14);
}

TEST(ObservedRadiance, BinnedBlackbodyApproachesExactColour) {
  // Bin averages of Planck on 4096 log bins (relative width 9e-4): the binning error of the
  // colour integral is second order, ~(0.5 nm / 100 nm)^2 ~ 2.5e-5 at most.
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.9, 4096);
  const Spectrum bb = Spectrum::blackbody(5500.0);
  std::vector<double> avg(grid.bins());
  for (int i = 0; i < grid.bins(); ++i) avg[i] = bb.average(grid.lower_nm(i), grid.upper_nm(i));
  const ObservedRadiance obs(grid, ViewMode::Full);
  for (double d : dopplers_for(0.9)) {
    EXPECT_LT(rel_diff(obs.reflected_xyz(avg, d), obs.emission_xyz(bb, d)), 1e-4) << d;
  }
}

TEST(ObservedRadiance, RangeCheckFiresAndTruncateCountsZero) {
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.5);
  const std::vector<double> flat(grid.bins(), 1.0);
  const ObservedRadiance strict(grid, ViewMode::Full), lenient(grid, ViewMode::Full, true);
  const double ok = doppler_min(0.5);
  EXPECT_TRUE(strict.covers(ok) && strict.covers(1.0 / ok));
  EXPECT_NO_THROW(strict.reflected_xyz(flat, ok));
  const double ahead = doppler_min(0.7), behind = 1.0 / ahead;
  EXPECT_GT(0.7, grid.max_beta_supported());
  EXPECT_FALSE(strict.covers(ahead));
  EXPECT_FALSE(strict.covers(behind));
  EXPECT_THROW(strict.reflected_xyz(flat, ahead), WavelengthRangeError);
  EXPECT_THROW(strict.reflected_xyz(flat, behind), WavelengthRangeError);
  try {
    strict.check_range(ahead);
    FAIL();
  } catch (const WavelengthRangeError& e) {
    EXPECT_NE(std::string(e.what()).find("max_beta_supported"), std::string::npos) << e.what();
  }
  // Truncated: the observed image of the grid ends at D max_nm; beyond, nothing.
  const Eigen::Vector3d expected = luminous_efficacy * std::pow(ahead, -5) *
                                   (cum(ahead * grid.max_nm()) - cum(cie_min_nm));
  EXPECT_LT(rel_diff(lenient.reflected_xyz(flat, ahead), expected), 1e-13);
  const RayRadiance ray{flat, nullptr, nullptr};
  EXPECT_THROW(strict.spectral(ray, ahead, 800.0), WavelengthRangeError);
  EXPECT_EQ(lenient.spectral(ray, ahead, 800.0), 0.0);
  // Emission only (a sky) is never range-checked: its spectrum is defined everywhere.
  const Spectrum sky = Spectrum::blackbody(10000.0, 1e-6);
  EXPECT_NO_THROW(strict.xyz(RayRadiance{{}, &sky, nullptr}, ahead));
  // Modes that do not shift need the window itself.
  const ObservedRadiance narrow(WavelengthGrid(400.0, 700.0, 10), ViewMode::Geometry);
  EXPECT_THROW(narrow.reflected_xyz(std::vector<double>(10, 1.0), 1.0), WavelengthRangeError);
}

TEST(ObservedRadiance, UniformSkyAndEmissionOnly) {
  const WavelengthGrid grid = WavelengthGrid::for_max_beta(0.9);
  const ObservedRadiance obs(grid, ViewMode::Full);
  const Spectrum sky = Spectrum::uniform(0.01);
  const RayRadiance ray{{}, &sky, nullptr};
  for (double d : {0.3, 1.0, 3.0}) {
    const Eigen::Vector3d expected = luminous_efficacy * std::pow(d, -5) * 0.01 * cum(cie_max_nm);
    EXPECT_LT(rel_diff(obs.xyz(ray, d), expected), 1e-12);  // Gauss sums of a linear integrand
  }
  EXPECT_EQ(obs.xyz(RayRadiance{}, 0.5), Eigen::Vector3d::Zero());  // black sky
}

}  // namespace
}  // namespace relrad
