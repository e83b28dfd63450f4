#include "view/emission_xyz_table.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "radiosity/cie.hpp"

namespace relrad {

namespace {

// Gauss-Legendre nodes on 1 nm intervals, with the weights already multiplied by the (linear
// within the interval) colour-matching functions.
struct CmfQuadrature {
  std::vector<double> nm;
  std::vector<Eigen::Vector3d> weight;
};

const CmfQuadrature& cmf_quadrature() {
  static const CmfQuadrature q = [] {
    constexpr std::array<double, 4> x{-0.8611363115940526, -0.3399810435848563,
                                      0.3399810435848563, 0.8611363115940526};
    constexpr std::array<double, 4> w{0.3478548451374538, 0.6521451548625461,
                                      0.6521451548625461, 0.3478548451374538};
    CmfQuadrature out;
    const int intervals = static_cast<int>(std::lround(cie_max_nm - cie_min_nm));
    for (int j = 0; j < intervals; ++j) {
      const double mid = cie_min_nm + j + 0.5;
      for (int i = 0; i < 4; ++i) {
        const double nm = mid + 0.5 * x[i];  // interval length 1 nm: Jacobian 1/2
        out.nm.push_back(nm);
        out.weight.push_back(0.5 * w[i] * cie_xyz_bar(nm));
      }
    }
    return out;
  }();
  return q;
}

// 4-point Lagrange weights at x for nodes -1, 0, 1, 2.
std::array<double, 4> lagrange4(double x) {
  return {-x * (x - 1.0) * (x - 2.0) / 6.0, (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
          -(x + 1.0) * x * (x - 2.0) / 2.0, (x + 1.0) * x * (x - 1.0) / 6.0};
}

// A tabulated spectrum is linear between its samples, which land at D * lambda_j in the observer
// frame. On such a piece [a, b] (observer nm) E(l' / D) = e_a + s (l' - a), so its integral
// against the CMFs is e_a (C0(b) - C0(a)) + s ((C1(b) - C1(a)) - a (C0(b) - C0(a))) with C0, C1
// the CMFs' cumulative integral and first moment: exact, and a few look-ups per sample (a
// per-pixel fallback when a kinked G(D) defeats the table). Outside the data the spectrum is
// zero or, for Clamp (and Error, which Spectrum evaluates as Clamp), constant.
Eigen::Vector3d tabulated_integral(const Spectrum& emission, double doppler) {
  const std::vector<double>& nm = emission.table_nm();
  const std::vector<double>& value = emission.table_values();
  auto piece = [](double a, double b, double value_a, double slope) -> Eigen::Vector3d {
    if (!(b > cie_min_nm && a < cie_max_nm)) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d c0 = cie_cumulative(b) - cie_cumulative(a);
    if (slope == 0.0) return value_a * c0;
    return value_a * c0 + slope * ((cie_first_moment(b) - cie_first_moment(a)) - a * c0);
  };
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j + 1 < nm.size(); ++j) {
    const double a = doppler * nm[j], b = doppler * nm[j + 1];
    sum += piece(a, b, value[j], (value[j + 1] - value[j]) / (b - a));
  }
  if (emission.extension() != Extension::Zero) {
    sum += piece(cie_min_nm, doppler * nm.front(), value.front(), 0.0);
    sum += piece(doppler * nm.back(), cie_max_nm, value.back(), 0.0);
  }
  return sum;
}

}  // namespace

Eigen::Vector3d shifted_cmf_integral(const Spectrum& emission, double doppler) {
  if (!(doppler > 0.0)) throw std::invalid_argument("shifted_cmf_integral: D must be > 0");
  if (emission.kind() == Spectrum::Kind::Tabulated) return tabulated_integral(emission, doppler);
  const CmfQuadrature& q = cmf_quadrature();
  const double inv_d = 1.0 / doppler;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < q.nm.size(); ++i) sum += emission(q.nm[i] * inv_d) * q.weight[i];
  return sum;
}

EmissionXyzTable::EmissionXyzTable(const Spectrum& emission, double d_min, double d_max,
                                   double log_step, double tolerance)
    : m_emission(emission) {
  if (!(d_min > 0.0 && d_min <= d_max) || !(log_step > 0.0) || !(tolerance > 0.0)) {
    throw std::invalid_argument(
        "EmissionXyzTable: need 0 < d_min <= d_max, log_step > 0 and tolerance > 0");
  }
  m_unshifted = shifted_cmf_integral(emission, 1.0);
  constexpr double finest_step = 1.0 / 1024.0;
  for (double step = log_step;; step *= 0.5) {
    m_max_error = build(std::log(d_min), std::log(d_max), step);
    if (m_max_error <= tolerance) return;
    if (step * 0.5 < finest_step) break;
  }
  m_values.clear();
  m_logs.clear();
  m_use_log.clear();
  m_max_error = 0.0;
}

double EmissionXyzTable::build(double lo, double hi, double log_step) {
  // Four nodes at least, for the cubic stencil.
  if (hi - lo < 3.0 * log_step) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 1.5 * log_step;
    hi = mid + 1.5 * log_step;
  }
  const int intervals = static_cast<int>(std::ceil((hi - lo) / log_step));
  m_log_min = lo;
  m_log_step = (hi - lo) / intervals;
  m_values.clear();
  m_logs.clear();
  m_use_log.clear();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i <= intervals; ++i) {
    const Eigen::Vector3d g = shifted_cmf_integral(m_emission, std::exp(lo + i * m_log_step));
    m_values.push_back(g);
    m_logs.push_back(g.unaryExpr([nan](double v) { return v > 0.0 ? std::log(v) : nan; }));
  }
  double peak = 0.0;
  for (const Eigen::Vector3d& g : m_values) peak = std::max(peak, g.cwiseAbs().maxCoeff());
  // Per interval and component, keep whichever reading (ln G or G) is closer at the midpoint:
  // ln G suits exponential tails (blackbodies), G suits the polynomial onset where a spectrum
  // with a cut-off enters or leaves the window.
  m_use_log.assign(intervals, {false, false, false});
  double error = 0.0;
  for (int i = 0; i < intervals; ++i) {
    const double log_d = lo + (i + 0.5) * m_log_step;
    const Eigen::Vector3d exact = shifted_cmf_integral(m_emission, std::exp(log_d));
    const Eigen::Vector3d linear = interpolate(log_d);
    m_use_log[i] = {true, true, true};
    const Eigen::Vector3d logarithmic = interpolate(log_d);  // NaN where some G <= 0
    const double scale = std::max(exact.cwiseAbs().maxCoeff(), 1e-9 * peak);
    for (int c = 0; c < 3; ++c) {
      const double e_lin = std::abs(linear[c] - exact[c]);
      const double e_log = std::abs(logarithmic[c] - exact[c]);
      m_use_log[i][c] = e_log < e_lin;  // false when e_log is NaN
      if (scale > 0.0) error = std::max(error, (m_use_log[i][c] ? e_log : e_lin) / scale);
    }
  }
  return error;
}

bool EmissionXyzTable::contains(double doppler) const {
  if (m_values.empty() || !(doppler > 0.0)) return false;
  const double t = (std::log(doppler) - m_log_min) / m_log_step;
  // 1e-9 of a step: rounding in the log of an end value must not force the slow path.
  return t >= -1e-9 && t <= static_cast<double>(m_values.size() - 1) + 1e-9;
}

Eigen::Vector3d EmissionXyzTable::shifted_integral(double doppler) const {
  if (!contains(doppler)) return shifted_cmf_integral(m_emission, doppler);
  return interpolate(std::log(doppler));
}

Eigen::Vector3d EmissionXyzTable::interpolate(double log_d) const {
  const double t = (log_d - m_log_min) / m_log_step;
  const int last = static_cast<int>(m_values.size()) - 1;
  // Stencil i-1 .. i+2 around the interval holding t, shifted inwards at the ends.
  const int i = std::clamp(static_cast<int>(std::floor(t)), 1, last - 2);
  const std::array<double, 4> w = lagrange4(t - i);
  const std::array<bool, 3> use_log =
      m_use_log.empty() ? std::array<bool, 3>{false, false, false}
                        : m_use_log[std::clamp(static_cast<int>(std::floor(t)), 0, last - 1)];
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      sum += w[k] * (use_log[c] ? m_logs[i - 1 + k][c] : m_values[i - 1 + k][c]);
    }
    out[c] = use_log[c] ? std::exp(sum) : sum;
  }
  return out;
}

}  // namespace relrad
