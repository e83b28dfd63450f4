// Log-spaced scene-frame wavelength bins and the Doppler range they cover.
#include "radiosity/wavelength_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "radiosity/spectrum.hpp"

namespace relrad {

WavelengthGrid::WavelengthGrid(double min_nm, double max_nm, int bins) {
  if (!(min_nm > 0.0 && max_nm > min_nm && std::isfinite(max_nm)) || bins < 1)
    throw std::invalid_argument("wavelength grid: need 0 < min_nm < max_nm and bins >= 1");
  m_edges.resize(bins + 1);
  const double log_min = std::log(min_nm), step = (std::log(max_nm) - log_min) / bins;
  for (int i = 0; i <= bins; ++i) m_edges[i] = std::exp(log_min + step * i);
  // The ends exactly as asked, so that coverage checks against them are not off by rounding.
  m_edges.front() = min_nm;
  m_edges.back() = max_nm;
}

WavelengthGrid WavelengthGrid::for_max_beta(double max_beta, int bins) {
  if (!(max_beta >= 0.0 && max_beta < 1.0))
    throw std::invalid_argument("wavelength grid: max_beta must be in [0, 1)");
  const double k = doppler_min(max_beta);
  const double lo = observer_min_nm * k * (1.0 - grid_margin),
               hi = observer_max_nm / k * (1.0 + grid_margin);
  return WavelengthGrid(lo, hi, bins > 0 ? bins : default_bins(lo, hi));
}

int default_bins(double min_nm, double max_nm) {
  // 1e-9: a range of exactly n default widths stays n bins despite round-off.
  const double n = std::log(max_nm / min_nm) / std::log(default_bin_ratio);
  return std::max(1, static_cast<int>(std::ceil(n - 1e-9)));
}

double WavelengthGrid::center_nm(int bin) const {
  return std::sqrt(m_edges[bin] * m_edges[bin + 1]);
}

int WavelengthGrid::bin_of(double wavelength_nm) const {
  if (!(wavelength_nm >= min_nm() && wavelength_nm <= max_nm())) return -1;
  const int n = bins();
  const double step = std::log(max_nm() / min_nm()) / n;
  int i =
      std::clamp(static_cast<int>(std::floor(std::log(wavelength_nm / min_nm()) / step)), 0, n - 1);
  // Rounding in the logarithm can land one bin off next to an edge; the edges decide.
  while (i > 0 && wavelength_nm < m_edges[i]) --i;
  while (i < n - 1 && wavelength_nm >= m_edges[i + 1]) ++i;
  return i;
}

double WavelengthGrid::max_beta_supported() const {
  // The observer window [360, 830] seen at D in [k, 1/k] needs [360 k, 830 / k] in the grid.
  const double k = std::max(min_nm() / observer_min_nm, observer_max_nm / max_nm());
  if (k > 1.0) return 0.0;
  return (1.0 - k * k) / (1.0 + k * k);
}

double doppler_min(double beta) { return std::sqrt((1.0 - beta) / (1.0 + beta)); }

Eigen::VectorXd bin_averages(const Spectrum& s, const WavelengthGrid& g) {
  Eigen::VectorXd avg(g.bins());
  for (int i = 0; i < g.bins(); ++i) avg[i] = s.average(g.lower_nm(i), g.upper_nm(i));
  return avg;
}

}  // namespace relrad
