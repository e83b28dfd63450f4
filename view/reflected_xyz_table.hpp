// Per-view table of the exact colour weights of the binned (reflected) radiance.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "view/observed_radiance.hpp"

namespace relrad {

/// The observed XYZ of binned radiance is linear in the bins: XYZ = sum_i avg_i W_i(D), with
/// W_i(D) = 683 D^-p (C(D e_i+1) - C(D e_i)) exact for piecewise-constant spectra. This caches
/// W(D) on a uniform grid in ln D over [d_min, d_max] (rows of bins x 3 weights) and
/// interpolates linearly between rows, so a pixel costs one dot product instead of 2 x bins
/// look-ups. Rows are computed by ObservedRadiance itself (one source of truth); the table
/// measures its interpolation error against it at every interval midpoint (max_error()).
/// Rows whose D the grid does not cover (and the mode does not truncate) are marked, so that a
/// renderer can report the range problem instead of drawing wrong colours.
class ReflectedXyzTable {
 public:
  /// 0 < d_min <= d_max; rows >= 2.
  ReflectedXyzTable(const ObservedRadiance& observed, double d_min, double d_max, int rows = 4096);

  /// Whether D lies in the table and its rows are covered by the grid.
  bool usable(double doppler) const;
  /// XYZ (Y in cd m^-2) of binned radiance `radiance` (grid.bins() floats, W m^-2 sr^-1 nm^-1).
  /// Precondition: usable(doppler).
  Eigen::Vector3d xyz(const float* radiance, double doppler) const;
  /// Largest |interpolated - exact| / max(|exact|, 1e-6 max|W|) over midpoints, bins, channels.
  double max_error() const { return m_max_error; }
  double d_min() const { return m_d_min; }
  double d_max() const { return m_d_max; }

 private:
  void exact_row(const ObservedRadiance& observed, double doppler, float* row) const;

  int m_bins;
  int m_rows;
  double m_d_min, m_d_max, m_log_min, m_log_step;
  std::vector<float> m_weights;      // rows x bins x 3
  std::vector<unsigned char> m_ok;   // per row: grid covers it (or truncation allowed)
  double m_max_error = 0.0;
};

}  // namespace relrad
