#include "view/observed_radiance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "radiosity/cie.hpp"

namespace relrad {

namespace {

// Stefan-Boltzmann constant, W m^-2 K^-4 (exact from the SI-defined h, c, k).
constexpr double stefan_boltzmann = 5.670374419e-8;
// Relative slack of the range check: end values are products of rounded logs and exps.
constexpr double range_slack = 1e-9;

Eigen::Vector3d cumulative_clamped(double nm) {
  return cie_cumulative(std::clamp(nm, cie_min_nm, cie_max_nm));
}

}  // namespace

ObservedRadiance::ObservedRadiance(WavelengthGrid grid, ViewMode mode, bool truncate)
    : m_grid(std::move(grid)), m_mode(mode), m_law(mode_law(mode)), m_truncate(truncate) {}

std::pair<double, double> ObservedRadiance::needed_range_nm(double doppler) const {
  return {scene_nm(observer_min_nm, doppler), scene_nm(observer_max_nm, doppler)};
}

bool ObservedRadiance::covers(double doppler) const {
  const auto [lo, hi] = needed_range_nm(doppler);
  return lo >= m_grid.min_nm() * (1.0 - range_slack) && hi <= m_grid.max_nm() * (1.0 + range_slack);
}

void ObservedRadiance::check_range(double doppler) const {
  if (!(doppler > 0.0)) throw std::invalid_argument("ObservedRadiance: D must be > 0");
  if (covers(doppler)) return;
  const auto [lo, hi] = needed_range_nm(doppler);
  std::ostringstream msg;
  msg << "observed window " << observer_min_nm << "-" << observer_max_nm << " nm at D = "
      << doppler << " (" << to_string(m_mode) << " mode) needs scene wavelengths " << lo << "-"
      << hi << " nm, but the wavelength grid covers " << m_grid.min_nm() << "-"
      << m_grid.max_nm() << " nm (max_beta_supported = " << m_grid.max_beta_supported()
      << "); solve the scene again with a larger wavelengths.max_beta, or truncate (count the "
         "missing wavelengths as zero)";
  throw WavelengthRangeError(msg.str());
}

void ObservedRadiance::check_reflected(std::span<const double> reflected) const {
  if (!reflected.empty() && static_cast<int>(reflected.size()) != m_grid.bins()) {
    throw std::invalid_argument("ObservedRadiance: reflected radiance has " +
                                std::to_string(reflected.size()) + " values, the grid " +
                                std::to_string(m_grid.bins()) + " bins");
  }
}

Eigen::Vector3d ObservedRadiance::xyz(const RayRadiance& ray, double doppler) const {
  Eigen::Vector3d out = reflected_xyz(ray.reflected, doppler);
  if (ray.emission) out += emission_xyz(*ray.emission, doppler, ray.emission_table);
  return out;
}

Eigen::Vector3d ObservedRadiance::reflected_xyz(std::span<const double> reflected,
                                                double doppler) const {
  check_reflected(reflected);
  if (reflected.empty()) return Eigen::Vector3d::Zero();
  return reflected_weights(doppler) *
         Eigen::Map<const Eigen::VectorXd>(reflected.data(), static_cast<Eigen::Index>(reflected.size()));
}

Eigen::Matrix3Xd ObservedRadiance::reflected_weights(double doppler) const {
  if (!m_truncate) check_range(doppler);
  const double shift = m_law.shifts ? doppler : 1.0;
  const std::vector<double>& edges = m_grid.edges_nm();
  Eigen::Matrix3Xd weights = Eigen::Matrix3Xd::Zero(3, m_grid.bins());
  // The observed pieces are shift times as wide as the scene bins, but the radiance per
  // observed nm is avg_i itself (times D^-p): the CMF integral carries the width.
  const double factor = luminous_efficacy * spectral_factor(m_law, doppler);
  // First bin whose observed image [shift e_i, shift e_i+1) reaches past 360 nm.
  const auto first = std::upper_bound(edges.begin(), edges.end(), observer_min_nm / shift);
  int bin = std::max(0, static_cast<int>(first - edges.begin()) - 1);
  Eigen::Vector3d c_lo = cumulative_clamped(shift * edges[bin]);
  for (; bin < m_grid.bins() && shift * edges[bin] < observer_max_nm; ++bin) {
    const Eigen::Vector3d c_hi = cumulative_clamped(shift * edges[bin + 1]);
    weights.col(bin) = factor * (c_hi - c_lo);
    c_lo = c_hi;
  }
  return weights;
}

Eigen::Vector3d ObservedRadiance::emission_xyz(const Spectrum& emission, double doppler,
                                               const EmissionXyzTable* table) const {
  if (!(doppler > 0.0)) throw std::invalid_argument("ObservedRadiance: D must be > 0");
  Eigen::Vector3d g;
  if (!m_law.shifts) {
    g = table ? table->unshifted_integral() : shifted_cmf_integral(emission, 1.0);
  } else {
    g = table ? table->shifted_integral(doppler) : shifted_cmf_integral(emission, doppler);
  }
  return luminous_efficacy * spectral_factor(m_law, doppler) * g;
}

double ObservedRadiance::total(const RayRadiance& ray, double doppler) const {
  if (!(doppler > 0.0)) throw std::invalid_argument("ObservedRadiance: D must be > 0");
  double l_total = reflected_total(ray.reflected);
  if (ray.emission) l_total += emission_total(*ray.emission);
  return total_factor(m_law, doppler) * l_total;
}

double ObservedRadiance::reflected_total(std::span<const double> reflected) const {
  check_reflected(reflected);
  double sum = 0.0;
  for (std::size_t i = 0; i < reflected.size(); ++i) {
    sum += reflected[i] * m_grid.width_nm(static_cast<int>(i));
  }
  return sum;
}

double ObservedRadiance::emission_total(const Spectrum& emission) const {
  if (emission.kind() == Spectrum::Kind::Blackbody) {
    const double t = emission.temperature_k();
    return emission.scale() * stefan_boltzmann * t * t * t * t / std::numbers::pi;
  }
  if (emission.kind() == Spectrum::Kind::Tabulated && emission.extension() == Extension::Zero) {
    return emission.integral(emission.data_min_nm(), emission.data_max_nm());
  }
  return emission.integral(m_grid.min_nm(), m_grid.max_nm());
}

double ObservedRadiance::spectral(const RayRadiance& ray, double doppler,
                                  double observed_nm) const {
  if (!(doppler > 0.0)) throw std::invalid_argument("ObservedRadiance: D must be > 0");
  check_reflected(ray.reflected);
  const double nm = scene_nm(observed_nm, doppler);
  double value = ray.emission ? (*ray.emission)(nm) : 0.0;
  if (!ray.reflected.empty()) {
    const int bin = m_grid.bin_of(nm);
    if (bin >= 0) {
      value += ray.reflected[bin];
    } else if (!m_truncate) {
      std::ostringstream msg;
      msg << "observed wavelength " << observed_nm << " nm at D = " << doppler
          << " needs scene wavelength " << nm << " nm, outside the wavelength grid "
          << m_grid.min_nm() << "-" << m_grid.max_nm()
          << " nm (max_beta_supported = " << m_grid.max_beta_supported()
          << "); solve the scene again with a larger wavelengths.max_beta, or truncate";
      throw WavelengthRangeError(msg.str());
    }
  }
  return spectral_factor(m_law, doppler) * value;
}

void ObservedRadiance::spectral(const RayRadiance& ray, double doppler,
                                std::span<const double> observed_nm,
                                std::span<double> out) const {
  if (out.size() != observed_nm.size()) {
    throw std::invalid_argument("ObservedRadiance::spectral: output size differs");
  }
  for (std::size_t i = 0; i < observed_nm.size(); ++i) {
    out[i] = spectral(ray, doppler, observed_nm[i]);
  }
}

}  // namespace relrad
