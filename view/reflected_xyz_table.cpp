#include "view/reflected_xyz_table.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace relrad {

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
  double scale = 0.0;
  for (float w : m_weights) scale = std::max(scale, static_cast<double>(std::fabs(w)));
  for (int r = 0; r + 1 < m_rows; ++r) {
    if (!m_ok[r] || !m_ok[r + 1]) continue;
    double d = std::exp(m_log_min + (r + 0.5) * m_log_step);
    exact_row(observed, d, exact.data());
    const float* a = &m_weights[static_cast<size_t>(r) * m_bins * 3];
    const float* b = a + m_bins * 3;
    for (int k = 0; k < m_bins * 3; ++k) {
      double interpolated = 0.5 * (a[k] + b[k]);
      double ref = exact[k];
      // Weights far below the largest one matter only in proportion to it.
      double err = std::fabs(interpolated - ref) / std::max(std::fabs(ref), 1e-6 * scale);
      m_max_error = std::max(m_max_error, err);
    }
  }
}

void ReflectedXyzTable::exact_row(const ObservedRadiance& observed, double doppler,
                                  float* row) const {
  std::vector<double> unit(m_bins, 0.0);
  for (int i = 0; i < m_bins; ++i) {
    unit[i] = 1.0;
    Eigen::Vector3d w = observed.reflected_xyz(unit, doppler);
    unit[i] = 0.0;
    for (int c = 0; c < 3; ++c) row[3 * i + c] = static_cast<float>(w[c]);
  }
}

bool ReflectedXyzTable::usable(double doppler) const {
  if (!(doppler >= m_d_min * (1 - 1e-12) && doppler <= m_d_max * (1 + 1e-12))) return false;
  double x = (std::log(doppler) - m_log_min) / m_log_step;
  int r = std::clamp(static_cast<int>(x), 0, m_rows - 2);
  return m_ok[r] && m_ok[r + 1];
}

Eigen::Vector3d ReflectedXyzTable::xyz(const float* radiance, double doppler) const {
  double x = (std::log(doppler) - m_log_min) / m_log_step;
  int r = std::clamp(static_cast<int>(x), 0, m_rows - 2);
  float t = static_cast<float>(std::clamp(x - r, 0.0, 1.0));
  const float* a = &m_weights[static_cast<size_t>(r) * m_bins * 3];
  const float* b = a + m_bins * 3;
  float sx = 0, sy = 0, sz = 0;
  for (int i = 0; i < m_bins; ++i) {
    float v = radiance[i];
    sx += v * (a[3 * i] + t * (b[3 * i] - a[3 * i]));
    sy += v * (a[3 * i + 1] + t * (b[3 * i + 1] - a[3 * i + 1]));
    sz += v * (a[3 * i + 2] + t * (b[3 * i + 2] - a[3 * i + 2]));
  }
  return {sx, sy, sz};
}

}  // namespace relrad
