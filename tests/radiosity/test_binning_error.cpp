// The error of carrying scene-frame spectra as bin averages on the log grid: colour of the
// Doppler-shifted radiance computed exactly and from the bins, for measured and blackbody spectra.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "radiosity/cie.hpp"
#include "radiosity/spectrum.hpp"
#include "radiosity/wavelength_grid.hpp"

namespace relrad {
namespace {

/// Columns of a CSV with a header line: [0] is the first column, then the others.
std::vector<std::vector<double>> read_columns(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::vector<std::vector<double>> cols;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    for (size_t k = 0; std::getline(ss, cell, ','); ++k) {
      if (cols.size() <= k) cols.resize(k + 1);
      cols[k].push_back(std::stod(cell));
    }
  }
  return cols;
}

/// A scene-frame radiance (reflectances: under E) and how the solver's bins hold it.
struct Case {
  std::string name;
  std::function<double(double)> exact;  // radiance at a scene-frame wavelength, nm
  std::function<Eigen::VectorXd(const WavelengthGrid&)> bins;
};

/// XYZ of the observed radiance L'(l') = D^-5 L(l' / D) without binning: 0.1 nm midpoint
/// sum against the interpolated CMFs (its own error ~1e-6 relative, far below binning).
Eigen::Vector3d exact_xyz(const std::function<double(double)>& l, double d) {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  const double h = 0.1;
  for (double lp = cie_min_nm + h / 2; lp < cie_max_nm; lp += h)
    xyz += h * l(lp / d) * cie_xyz_bar(lp);
  return std::pow(d, -5.0) * xyz;
}

/// The same from bin averages: exact for a piecewise-constant spectrum, bin i covering
/// [D e_i, D e_i+1] in the observer frame.
Eigen::Vector3d binned_xyz(const Eigen::VectorXd& avg, const WavelengthGrid& g, double d) {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  for (int i = 0; i < g.bins(); ++i)
    xyz += avg[i] * (cie_cumulative(d * g.upper_nm(i)) - cie_cumulative(d * g.lower_nm(i)));
  return std::pow(d, -5.0) * xyz;
}

Eigen::Vector2d xy(const Eigen::Vector3d& c) { return c.head<2>() / c.sum(); }

TEST(BinningError, CornellAndBlackbodies) {
  const std::string dir = std::string(RELRAD_SOURCE_DIR) + "/examples/cornell_box/";
  const auto refl = read_columns(dir + "cornell_box_reflectance.csv");
  const auto light = read_columns(dir + "cornell_box_light.csv");
  ASSERT_EQ(refl.size(), 4u);
  ASSERT_EQ(light.size(), 2u);
  const Spectrum lamp = Spectrum::tabulated(light[0], light[1], Extension::Zero);
  const char* wall[3] = {"white", "green", "red"};

  std::vector<Case> cases;
  for (int w = 0; w < 3; ++w) {  // reflectances under E, clamped outside 400-700 nm
    const Spectrum rho = Spectrum::tabulated(refl[0], refl[1 + w], Extension::Clamp);
    cases.push_back(
        {wall[w], rho, [rho](const WavelengthGrid& g) { return bin_averages(rho, g); }});
  }
  cases.push_back(
      {"light", lamp, [lamp](const WavelengthGrid& g) { return bin_averages(lamp, g); }});
  for (int w = 0; w < 3; ++w) {  // one bounce: the solver multiplies bin averages, not spectra
    const Spectrum rho = Spectrum::tabulated(refl[0], refl[1 + w], Extension::Clamp);
    const auto bounce = [rho, lamp](double l) { return rho(l) * lamp(l); };
    cases.push_back({std::string(wall[w]) + "*light", bounce, [rho, lamp](const WavelengthGrid& g) {
                       return Eigen::VectorXd(
                           bin_averages(rho, g).cwiseProduct(bin_averages(lamp, g)));
                     }});
  }
  for (double t : {3000.0, 5762.0, 10000.0}) {
    const Spectrum bb = Spectrum::blackbody(t);
    cases.push_back({"blackbody " + std::to_string(static_cast<int>(t)), bb,
                     [bb](const WavelengthGrid& g) { return bin_averages(bb, g); }});
  }

  const double beta = 0.9, k = doppler_min(beta);
  const double dopplers[] = {k, 0.5, 0.8, 1.0, 1.25, 2.0, 1.0 / k};
  // 32, 64 and 128 bins, and the default width (2% per bin: 191 bins at 0.9c).
  const int bin_counts[4] = {32, 64, 128, WavelengthGrid::for_max_beta(beta).bins()};
  // Worst errors per bin count, [0] measured Cornell spectra, [1] blackbodies.
  double max_lum[2][4] = {}, max_xy[2][4] = {};
  std::printf(
      "binning error at max_beta %.2f (grid %.1f-%.1f nm): rel. luminance error / xy error\n", beta,
      WavelengthGrid::for_max_beta(beta).min_nm(), WavelengthGrid::for_max_beta(beta).max_nm());
  std::printf("%-16s %6s %9s %21s %21s %21s %17s %3d\n", "spectrum", "D", "D^5Y/Y1", "32 bins",
              "64 bins", "128 bins", "default:", bin_counts[3]);
  for (size_t c = 0; c < cases.size(); ++c) {
    const Case& cs = cases[c];
    const int family = c < 7 ? 0 : 1;
    const double y1 = exact_xyz(cs.exact, 1.0).y();
    for (double d : dopplers) {
      const Eigen::Vector3d e = exact_xyz(cs.exact, d);
      // Brightness of the window's light before the D^-5 boost, relative to D = 1. Views under
      // 1% of it are dark (the lamp's edge at 400 nm, a Wien tail): their relative error comes
      // from one or two bins and is reported but not bounded.
      const double faint = std::pow(d, 5.0) * e.y() / y1;
      std::string cells;
      for (int b = 0; b < 4; ++b) {
        const WavelengthGrid g = WavelengthGrid::for_max_beta(beta, bin_counts[b]);
        const Eigen::Vector3d q = binned_xyz(cs.bins(g), g, d);
        char cell[64];
        if (e.y() <= 0.0) {
          std::snprintf(cell, sizeof cell, " %21s", "(dark)");
        } else {
          const double lum = std::abs(q.y() / e.y() - 1.0), dxy = (xy(q) - xy(e)).norm();
          if (faint >= 0.01) {
            max_lum[family][b] = std::max(max_lum[family][b], lum);
            max_xy[family][b] = std::max(max_xy[family][b], dxy);
          }
          std::snprintf(cell, sizeof cell, " %10.2e/%10.2e", lum, dxy);
        }
        cells += cell;
      }
      std::printf("%-16s %6.3f %9.2e%s%s\n", cs.name.c_str(), d, faint, cells.c_str(),
                  faint < 0.01 ? "  faint" : "");
    }
  }
  for (int f = 0; f < 2; ++f)
    std::printf(
        "max (%s, not faint): luminance %.2e %.2e %.2e %.2e, xy %.2e %.2e %.2e %.2e "
        "(32/64/128/%d bins)\n",
        f == 0 ? "Cornell" : "blackbodies", max_lum[f][0], max_lum[f][1], max_lum[f][2],
        max_lum[f][3], max_xy[f][0], max_xy[f][1], max_xy[f][2], max_xy[f][3], bin_counts[3]);
  // The default width's promise (wavelength_grid.hpp): the measured Cornell paints within 1%
  // of luminance at every Doppler factor of 0.9c that is not faint.
  EXPECT_LT(max_lum[0][3], 0.01);
  EXPECT_LT(max_lum[1][3], max_lum[1][2]);
  // Bounds at 64 bins (the default before the 2% width), observed above (README, Spectra) with ~20% headroom for
  // changes in the grid's rounding. Blackbodies are smooth: < 1% luminance, < 0.005 xy.
  EXPECT_LT(max_lum[1][1], 0.01);
  EXPECT_LT(max_xy[1][1], 0.005);
  // The measured red and green walls rise over 30-50 nm, about one 64-bin width (6.1% of the
  // wavelength at 0.9c): observed up to 5.5% luminance (green*light, D = 1.25) and 0.032 in xy
  // (red*light, D = 0.8). Those are the stated errors; 128 bins give 1.3% and 0.010.
  EXPECT_LT(max_lum[0][1], 0.065);
  EXPECT_LT(max_xy[0][1], 0.04);
  // Piecewise-constant averaging is second order in the bin width: doubling the bins must cut
  // the worst error by well over 2 (observed: about 4).
  for (int f = 0; f < 2; ++f)
    for (int b = 0; b < 2; ++b) {
      EXPECT_LT(max_lum[f][b + 1], max_lum[f][b] / 2.5) << f << " " << b;
      EXPECT_LT(max_xy[f][b + 1], max_xy[f][b] / 2.0) << f << " " << b;
    }
}

}  // namespace
}  // namespace relrad
