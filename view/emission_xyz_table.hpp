// Colour of a Doppler-shifted emission spectrum: exact quadrature and a per-emitter cache.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "radiosity/spectrum.hpp"

namespace relrad {

/// G(D) = integral over 360-830 nm of E(lambda' / D) (xbar, ybar, zbar)(lambda') dlambda', in
/// E-units times nm (no 683 lm/W, no D^-p). The CIE tables are piecewise linear on 1 nm.
/// Tabulated E (piecewise linear between its samples, which land at D * lambda_j): closed form
/// per piece from the CMFs' cumulative integral and first moment, exact up to rounding, at
/// four table look-ups per sample.
/// Other E: 4-point Gauss-Legendre per 1 nm interval, exact for E of degree <= 6 there; for
/// the smooth kinds (blackbody, uniform, sRGB sigmoid) relative error at rounding level.
Eigen::Vector3d shifted_cmf_integral(const Spectrum& emission, double doppler);

/// Cache of G(D) (see shifted_cmf_integral) for one emission spectrum over [d_min, d_max],
/// tabulated on a uniform grid in ln D and read by 4-point Lagrange interpolation, of ln G or
/// of G, whichever is closer to the exact value at the interval midpoint (per component).
/// The table measures its error at every interval midpoint against the exact quadrature, as
/// max_c |G_c - exact_c| / max(max_c |exact_c|, 1e-9 * largest |G_c| in the table) (an error
/// relative to the colour's size, not to each component: Z is exactly 0 for red spectra), and
/// halves its step until that is
/// <= tolerance; if even the finest step (1/1024) misses it (spectra with kinks or lines make G
/// non-smooth in D), the table is disabled and every call is an exact quadrature.
/// Measured at the default step 1/128 for blackbodies of 1000-30000 K, D over the ranges of
/// beta 0.5 and 0.99: <= 2.5e-9. Piecewise-linear tables that stay continuous (Clamp) meet
/// 1e-5 at step 1/256-1/512 up to beta ~0.5; tables with jumps (Extension::Zero at a nonzero
/// end value) or narrow lines give a G that is only C^1 in D and fall back to the exact
/// closed form (a few look-ups per sample of E, per call). Outside [d_min, d_max]: exact quadrature as well.
/// So a table is never less accurate than `tolerance`, at worst slower.
class EmissionXyzTable {
 public:
  EmissionXyzTable() = default;
  /// 0 < d_min <= d_max; log_step: initial node spacing in ln D; tolerance: see above (the
  /// default 1e-5 is ~50x below the resolution of a half-float image, 2^-11).
  EmissionXyzTable(const Spectrum& emission, double d_min, double d_max,
                   double log_step = 1.0 / 128.0, double tolerance = 1e-5);

  const Spectrum& emission() const { return m_emission; }
  bool contains(double doppler) const;
  /// G(D) from the table (exact fallback outside it).
  Eigen::Vector3d shifted_integral(double doppler) const;
  /// G(1), exact: the unshifted colour integral, for modes that do not shift.
  const Eigen::Vector3d& unshifted_integral() const { return m_unshifted; }
  /// Largest interpolation error found at the interval midpoints of the final step (relative
  /// to the colour, as above); 0 if the table was disabled.
  double max_error() const { return m_max_error; }
  /// False if the tolerance could not be met: all calls are exact quadratures.
  bool enabled() const { return !m_values.empty(); }
  int nodes() const { return static_cast<int>(m_values.size()); }
  double log_step() const { return m_log_step; }

 private:
  Eigen::Vector3d interpolate(double log_d) const;
  /// Fill the nodes for [lo, hi] at about log_step; returns the midpoint error.
  double build(double lo, double hi, double log_step);

  Spectrum m_emission;
  double m_log_min = 0.0;
  double m_log_step = 1.0;
  std::vector<Eigen::Vector3d> m_values;  // G at ln D = m_log_min + i * m_log_step
  std::vector<Eigen::Vector3d> m_logs;    // ln G, or NaN where G <= 0
  std::vector<std::array<bool, 3>> m_use_log;  // per interval and component: read ln G
  Eigen::Vector3d m_unshifted = Eigen::Vector3d::Zero();
  double m_max_error = 0.0;
};

}  // namespace relrad
