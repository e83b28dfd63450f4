// CIE 1931 2-degree standard observer, compiled in from radiosity/data/cie1931_2deg_1nm.csv.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace relrad {

class Spectrum;

/// Shortest and longest wavelength of the colour-matching tables, nm.
inline constexpr double cie_min_nm = 360.0;
inline constexpr double cie_max_nm = 830.0;
/// Luminous efficacy of the CIE standard, lm/W.
inline constexpr double luminous_efficacy = 683.0;

/// xbar, ybar, zbar at wavelength_nm (linear interpolation of the 1 nm table; 0 outside).
Eigen::Vector3d cie_xyz_bar(double wavelength_nm);

/// Integral of (xbar, ybar, zbar) from 360 nm to wavelength_nm of the piecewise-linear
/// tables, in nm. Exact (no sampling), so the XYZ of a piecewise-constant spectrum costs two
/// look-ups per piece.
Eigen::Vector3d cie_cumulative(double wavelength_nm);
/// First moment: integral of lambda (xbar, ybar, zbar) from 360 nm to wavelength_nm, nm^2, exact
/// for the piecewise-linear tables. With cie_cumulative it integrates any linear spectrum
/// a + b lambda against the CMFs in closed form.
Eigen::Vector3d cie_first_moment(double wavelength_nm);

/// One node of the quadrature used for integrals against the colour-matching functions on
/// [360, 830] nm: 4-point Gauss-Legendre on each 1 nm table interval. weight = w * bar(nm), in
/// nm, so that integral f (xbar, ybar, zbar) = sum weight * f(nm) (exact for f of degree <= 6
/// per interval; the fit of sRGB spectra and spectrum_xyz share it).
struct CieNode {
  double nm;
  Eigen::Vector3d weight;
};
const std::vector<CieNode>& cie_quadrature();

/// Tristimulus XYZ of a spectral radiance (W m^-2 sr^-1 nm^-1), including the 683 lm/W
/// factor, so that Y is luminance in cd m^-2. Integrated on a 1 nm (or finer) grid.
Eigen::Vector3d spectrum_xyz(const Spectrum& radiance);

/// Luminance in cd m^-2 of a spectral radiance in W m^-2 sr^-1 nm^-1.
double spectrum_luminance(const Spectrum& radiance);

/// XYZ (any scale) to linear sRGB, D65, IEC 61966-2-1.
Eigen::Vector3d xyz_to_linear_srgb(const Eigen::Vector3d& xyz);
Eigen::Vector3d linear_srgb_to_xyz(const Eigen::Vector3d& rgb);

}  // namespace relrad
