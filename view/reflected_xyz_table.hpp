// Per-view table of the exact colour weights of the binned (reflected) radiance.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "view/observed_radiance.hpp"

namespace relrad {

/// The observed XYZ of binned radiance is linear in the bins: XYZ = sum_i avg_i W_i(D), with
/// W_i(D) = 683 D^-p (C(D e_i+1) - C(D e_i)) exact for piecewise-constant spectra. This caches
/// W(D) on a uniform grid in ln D over [d_min, d_max] (rows of 3 channels x bins weights, each
/// channel contiguous so that a pixel costs six vectorised dot products) and interpolates
/// linearly between rows. Rows are computed by ObservedRadiance itself (one source of truth);
/// the table measures its interpolation error against it at every interval midpoint
/// (max_error()). Rows whose D the grid does not cover (and the mode does not truncate) are
/// marked, so that a renderer can report the range problem instead of drawing wrong colours.
class ReflectedXyzTable {
 public:
  /// Where a Doppler factor falls in the table: the row below it, the fraction t in [0, 1]
  /// towards the next row, and whether both rows are usable.
  struct Lookup {
    int row = 0;
    double t = 0.0;
    bool usable = false;
  };

  /// 0 < d_min <= d_max; rows >= 2.
  ReflectedXyzTable(const ObservedRadiance& observed, double d_min, double d_max, int rows = 4096);

  /// Locate D (one logarithm); usable is false outside [d_min, d_max] or on uncovered rows.
  Lookup locate(double doppler) const;
  /// Whether D lies in the table and its rows are covered by the grid.
  bool usable(double doppler) const { return locate(doppler).usable; }
  /// XYZ (Y in cd m^-2) of binned radiance `radiance` (bins() floats, W m^-2 sr^-1 nm^-1) at
  /// a located D. Precondition: at.usable.
  Eigen::Vector3d xyz(const float* radiance, const Lookup& at) const;
  /// XYZ of the barycentric mix w0 ra + u rb + v rc of three vertex radiances (bins() floats
  /// each) in one pass, without forming the mix in memory: what a pixel costs. Sums run in 8
  /// fixed float lanes, so the result does not depend on the machine's vector width.
  Eigen::Vector3d xyz(const float* ra, const float* rb, const float* rc, float w0, float u,
                      float v, const Lookup& at) const;
  /// The same for a Doppler factor. Precondition: usable(doppler).
  Eigen::Vector3d xyz(const float* radiance, double doppler) const {
    return xyz(radiance, locate(doppler));
  }
  /// Largest max_{i,c} |interpolated - exact W_ic| / max_{i,c} |exact W_ic| over the interval
  /// midpoints D: an error relative to the largest weight at that D, not to each weight (bins
  /// whose image is entering the 360-830 nm window have tiny weights with a kink in D, which
  /// linear interpolation gets only to O(1) of themselves). So the XYZ of any binned radiance
  /// errs by at most about max_error x max|W(D)| x sum_i |avg_i| (up to 2x that between
  /// midpoints, where a kink sits off-centre).
  double max_error() const { return m_max_error; }
  double d_min() const { return m_d_min; }
  double d_max() const { return m_d_max; }
  int bins() const { return m_bins; }
  int rows() const { return m_rows; }

 private:
  /// W(D) for every bin into row (3 x bins, channel-major).
  void exact_row(const ObservedRadiance& observed, double doppler, float* row) const;
  const float* row(int r) const { return &m_weights[static_cast<size_t>(r) * 3 * m_bins]; }

  int m_bins;
  int m_rows;
  double m_d_min, m_d_max, m_log_min, m_log_step;
  std::vector<float> m_weights;      // rows x 3 x bins
  std::vector<unsigned char> m_ok;   // per row: grid covers it (or truncation allowed)
  double m_max_error = 0.0;
};

}  // namespace relrad
