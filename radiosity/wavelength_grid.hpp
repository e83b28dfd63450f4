// The scene-frame wavelength grid on which reflected radiosity is carried.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace relrad {

class Spectrum;

/// Observer-frame window whose colour must be computable: the CIE tables' range, nm.
inline constexpr double observer_min_nm = 360.0;
inline constexpr double observer_max_nm = 830.0;

/// Default bin width: each bin spans at most this ratio of wavelengths (2%). The measured
/// Cornell paints under its lamp, seen at any Doppler factor of 0.9c, then lose at most 0.6%
/// of their luminance to the binning (64 bins over 0.9c's range, 6.1% each: 5.5%; the error
/// falls about 4x per halving of the width; tests/radiosity/test_binning_error.cpp).
inline constexpr double default_bin_ratio = 1.02;

/// Bins of the default width over [min_nm, max_nm]: ceil(ln(max / min) / ln 1.02), at least 1
/// (191 for the range of max_beta 0.9, 82.6-3618 nm; 98 for 0.5; 29 for 400-700 nm).
int default_bins(double min_nm, double max_nm);

/// Log-spaced bins [edge_i, edge_i+1) in nm. Log spacing makes a Doppler shift (a constant
/// factor on wavelength) move every bin by the same number of bins.
class WavelengthGrid {
 public:
  WavelengthGrid() = default;
  /// min_nm < max_nm, both > 0, bins >= 1.
  WavelengthGrid(double min_nm, double max_nm, int bins);
  /// The range that keeps the observer window [360, 830] nm inside the grid for every viewing
  /// direction of every observer with speed <= max_beta: [360 k, 830 / k], k = sqrt((1-b)/(1+b)),
  /// widened by grid_margin on both ends; 0 <= max_beta < 1.
  /// bins 0: default_bins of that range.
  static WavelengthGrid for_max_beta(double max_beta, int bins = 0);

  int bins() const { return static_cast<int>(m_edges.size()) - 1; }
  double min_nm() const { return m_edges.front(); }
  double max_nm() const { return m_edges.back(); }
  const std::vector<double>& edges_nm() const { return m_edges; }
  double lower_nm(int bin) const { return m_edges[bin]; }
  double upper_nm(int bin) const { return m_edges[bin + 1]; }
  double width_nm(int bin) const { return m_edges[bin + 1] - m_edges[bin]; }
  /// Geometric centre of a bin, nm.
  double center_nm(int bin) const;
  /// Bin holding wavelength_nm, or -1 outside [min_nm, max_nm].
  int bin_of(double wavelength_nm) const;
  /// The highest observer speed for which the observer window maps inside this grid in every
  /// direction (0 if even beta = 0 does not fit).
  double max_beta_supported() const;

 private:
  std::vector<double> m_edges{observer_min_nm, observer_max_nm};
};

/// Relative margin for_max_beta adds on both ends so that the boundary wavelengths are inside.
inline constexpr double grid_margin = 1e-9;

/// Bin averages of s on g (exact integral over each bin / its width), in the units of s.
Eigen::VectorXd bin_averages(const Spectrum& s, const WavelengthGrid& g);

/// Doppler range factor k = sqrt((1 - beta) / (1 + beta)): the smallest D at speed beta.
double doppler_min(double beta);

}  // namespace relrad
