// What the observer measures along one ray: the scene-frame radiance transformed by the
// Doppler factor D, as CIE XYZ, as a total (grey) radiance, or as a spectrum.
#pragma once

#include <span>
#include <stdexcept>
#include <utility>

#include <Eigen/Core>

#include "radiosity/spectrum.hpp"
#include "radiosity/wavelength_grid.hpp"
#include "view/emission_xyz_table.hpp"
#include "view/view_mode.hpp"

namespace relrad {

/// Scene-frame (S) radiance arriving along one ray. Either part may be absent: a sky or a bare
/// emitter is emission only; a non-emitting surface is reflected only.
struct RayRadiance {
  /// Reflected part on the scene WavelengthGrid: bin averages of radiance, W m^-2 sr^-1 nm^-1
  /// (a diffuse patch's reflected radiosity / pi). Empty, or exactly grid.bins() values.
  std::span<const double> reflected;
  /// Exact emitted radiance spectrum, W m^-2 sr^-1 nm^-1; null for none.
  const Spectrum* emission = nullptr;
  /// Optional cache of `emission`'s colour (same spectrum!); null: exact quadrature per call.
  const EmissionXyzTable* emission_table = nullptr;
};

/// Thrown when the observed window 360-830 nm needs scene wavelengths the grid lacks.
class WavelengthRangeError : public std::out_of_range {
 public:
  using std::out_of_range::out_of_range;
};

/// Observer-frame radiance for one ViewMode (spectral law L'(l') = D^-p L(l' / D^s), see
/// view_mode.hpp) on one scene wavelength grid. The reflected part is piecewise constant on
/// the bins [e_i, e_i+1), so its observed spectrum is piecewise constant on [D e_i, D e_i+1)
/// and its XYZ is exact: 683 D^-p sum_i avg_i (C(D e_i+1) - C(D e_i)), C = cie_cumulative.
/// Range: at D the reflected part needs scene wavelengths [360 / D, 830 / D] (shifting modes)
/// or [360, 830]; if the grid lacks them, calls throw WavelengthRangeError, unless `truncate`,
/// where missing wavelengths count as zero. Emission is evaluated directly (spectra are
/// defined, or extended by their own rule, everywhere), so it is never range-checked.
class ObservedRadiance {
 public:
  explicit ObservedRadiance(WavelengthGrid grid, ViewMode mode = ViewMode::Full,
                            bool truncate = false);

  const WavelengthGrid& grid() const { return m_grid; }
  ViewMode mode() const { return m_mode; }
  const ModeLaw& law() const { return m_law; }
  bool truncate() const { return m_truncate; }

  /// Scene wavelengths (nm) the observer window needs at D, for this mode.
  std::pair<double, double> needed_range_nm(double doppler) const;
  /// Whether the grid holds needed_range_nm(D) (to a relative 1e-9: end rounding).
  bool covers(double doppler) const;
  /// Throws WavelengthRangeError naming the range needed, the grid's, and its max beta.
  void check_range(double doppler) const;

  /// Observed XYZ, Y in cd m^-2 (683 lm/W included): reflected plus emitted part.
  Eigen::Vector3d xyz(const RayRadiance& ray, double doppler) const;
  Eigen::Vector3d reflected_xyz(std::span<const double> reflected, double doppler) const;
  /// Column i: the observed XYZ (cd m^-2) of 1 W m^-2 sr^-1 nm^-1 in bin i alone, i.e. the
  /// exact weights 683 D^-p (C(D e_i+1) - C(D e_i)) that reflected_xyz sums; 3 x bins, one pass.
  Eigen::Matrix3Xd reflected_weights(double doppler) const;
  /// Emission: 683 D^-p G(D^s) with G from the table if given, else by exact quadrature
  /// (see shifted_cmf_integral for the accuracy).
  Eigen::Vector3d emission_xyz(const Spectrum& emission, double doppler,
                               const EmissionXyzTable* table = nullptr) const;

  /// Observed total radiance over all wavelengths, W m^-2 sr^-1: D^-q L_total (Eq. 15).
  double total(const RayRadiance& ray, double doppler) const;
  /// L_total of the reflected part: sum_i avg_i width_i over the grid.
  double reflected_total(std::span<const double> reflected) const;
  /// L_total of an emission spectrum: blackbody, sigma T^4 / pi times its scale (closed form);
  /// tabulated with Extension::Zero, its integral over its data; otherwise (a uniform or
  /// clamped spectrum has no finite integral over all wavelengths) over the grid's range.
  double emission_total(const Spectrum& emission) const;

  /// Observed spectral radiance at observer wavelength observed_nm, W m^-2 sr^-1 nm^-1.
  double spectral(const RayRadiance& ray, double doppler, double observed_nm) const;
  /// The same at many wavelengths; out.size() == observed_nm.size().
  void spectral(const RayRadiance& ray, double doppler, std::span<const double> observed_nm,
                std::span<double> out) const;

 private:
  /// Scene wavelength of observer wavelength l' in this mode: l' / D or l'.
  double scene_nm(double observed_nm, double doppler) const {
    return m_law.shifts ? observed_nm / doppler : observed_nm;
  }
  void check_reflected(std::span<const double> reflected) const;

  WavelengthGrid m_grid;
  ViewMode m_mode;
  ModeLaw m_law;
  bool m_truncate;
};

}  // namespace relrad
