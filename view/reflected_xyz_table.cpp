#include "view/reflected_xyz_table.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace relrad {

namespace {

using ConstVector = Eigen::Map<const Eigen::VectorXf>;

}  // namespace

ReflectedXyzTable::ReflectedXyzTable(const ObservedRadiance& observed, double d_min,
                                     double d_max, int rows)
    : m_bins(observed.grid().bins()), m_rows(std::max(rows, 2)), m_d_min(d_min), m_d_max(d_max) {
  if (!(d_min > 0.0) || !(d_max >= d_min)) throw std::invalid_argument("bad Doppler range");
  m_log_min = std::log(d_min);
  m_log_step = std::max(std::log(d_max) - m_log_min, 1e-12) / (m_rows - 1);
  m_weights.resize(static_cast<size_t>(m_rows) * m_bins * 3);
  m_ok.resize(m_rows);
  for (int r = 0; r < m_rows; ++r) {
    double d = std::exp(m_log_min + r * m_log_step);
    m_ok[r] = observed.truncate() || observed.covers(d);
    if (m_ok[r]) exact_row(observed, d, &m_weights[static_cast<size_t>(r) * m_bins * 3]);
  }
  // Self-check at the interval midpoints, where linear interpolation errs most.
  std::vector<float> exact(static_cast<size_t>(m_bins) * 3);
  for (int r = 0; r + 1 < m_rows; ++r) {
    if (!m_ok[r] || !m_ok[r + 1]) continue;
    double d = std::exp(m_log_min + (r + 0.5) * m_log_step);
    exact_row(observed, d, exact.data());
    const float* a = row(r);
    const float* b = row(r + 1);
    double largest = 0.0, worst = 0.0;
    for (int k = 0; k < m_bins * 3; ++k) {
      const double interpolated = 0.5 * (static_cast<double>(a[k]) + b[k]);
      largest = std::max(largest, std::fabs(static_cast<double>(exact[k])));
      worst = std::max(worst, std::fabs(interpolated - exact[k]));
    }
    if (largest > 0.0) m_max_error = std::max(m_max_error, worst / largest);
  }
}

void ReflectedXyzTable::exact_row(const ObservedRadiance& observed, double doppler,
                                  float* row) const {
  const Eigen::Matrix3Xd w = observed.reflected_weights(doppler);
  for (int i = 0; i < m_bins; ++i)
    for (int c = 0; c < 3; ++c) row[c * m_bins + i] = static_cast<float>(w(c, i));
}

ReflectedXyzTable::Lookup ReflectedXyzTable::locate(double doppler) const {
  Lookup at;
  // 1e-12: rounding of the range ends (products of logs and exps) must not count as outside.
  if (!(doppler >= m_d_min * (1 - 1e-12) && doppler <= m_d_max * (1 + 1e-12))) return at;
  const double x = (std::log(doppler) - m_log_min) / m_log_step;
  at.row = std::clamp(static_cast<int>(x), 0, m_rows - 2);
  at.t = std::clamp(x - at.row, 0.0, 1.0);
  at.usable = m_ok[at.row] && m_ok[at.row + 1];
  return at;
}

Eigen::Vector3d ReflectedXyzTable::xyz(const float* radiance, const Lookup& at) const {
  const ConstVector r(radiance, m_bins);
  const float* a = row(at.row);
  const float* b = row(at.row + 1);
  Eigen::Vector3d out;
  // Interpolating the two dot products equals the dot product with the interpolated row.
  for (int c = 0; c < 3; ++c) {
    const double sa = ConstVector(a + c * m_bins, m_bins).dot(r);
    const double sb = ConstVector(b + c * m_bins, m_bins).dot(r);
    out[c] = sa + at.t * (sb - sa);
  }
  return out;
}

Eigen::Vector3d ReflectedXyzTable::xyz(const float* ra, const float* rb, const float* rc,
                                       float w0, float u, float v, const Lookup& at) const {
  constexpr int lanes = 8;
  const float* a = row(at.row);
  const float* b = row(at.row + 1);
  const int n = m_bins;
  // acc[c][lane] for row a (c = 0..2) and row b (c = 3..5); plain arrays the compiler maps to
  // vector registers.
  float acc[6][lanes] = {};
  auto add = [&](int i, int lane) {
    const float r = w0 * ra[i] + u * rb[i] + v * rc[i];
    for (int c = 0; c < 3; ++c) {
      acc[c][lane] += r * a[c * n + i];
      acc[3 + c][lane] += r * b[c * n + i];
    }
  };
  int i = 0;
  for (; i + lanes <= n; i += lanes)
    for (int lane = 0; lane < lanes; ++lane) add(i + lane, lane);
  for (int lane = 0; i < n; ++i, ++lane) add(i, lane);
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    double sa = 0.0, sb = 0.0;
    for (int lane = 0; lane < lanes; ++lane) {
      sa += acc[c][lane];
      sb += acc[3 + c][lane];
    }
    out[c] = sa + at.t * (sb - sa);
  }
  return out;
}

}  // namespace relrad
