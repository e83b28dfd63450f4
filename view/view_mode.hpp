// Which relativistic effects a view shows: the transformation law of radiance per mode.
#pragma once

#include <cmath>
#include <optional>
#include <string_view>

namespace relrad {

/// Spectral law L'(lambda') = D^-p L(lambda' / D^s) (s = 1 if the mode shifts wavelengths,
/// else 0) and grey law L'_total = D^-q L_total, with D = lambda' / lambda:
///   full        p = 5, shift, q = 4   (Weiskopf et al. 1999, Eq. 14 and 15)
///   geometry    p = 0, -,     q = 0   (aberration only: the scene frame's colours)
///   doppler     p = 0, shift, q = 0   (colour shift only; brightness left alone, so the grey
///                                      total stays L_total although the shifted spectrum
///                                      integrates to D L_total)
///   searchlight p = 4, -,     q = 4   (brightness only: the scene frame's colours scaled)
///   chang1996   p = 1, shift, q = 1   (Chang et al. 1996, their Eq. 39 and 38: the result
///                                      the paper corrects; spectral and grey laws disagree)
/// The geometry (aberration, which pixel sees what) is the same in every mode.
enum class ViewMode { Full, Geometry, Doppler, Searchlight, Chang1996 };

/// The exponents of a mode (see ViewMode).
struct ModeLaw {
  int spectral_power = 5;  // p
  bool shifts = true;      // s
  int total_power = 4;     // q
};

ModeLaw mode_law(ViewMode mode);
/// "full", "geometry", "doppler", "searchlight", "chang1996".
const char* to_string(ViewMode mode);
/// Inverse of to_string; empty for an unknown name.
std::optional<ViewMode> parse_view_mode(std::string_view name);

/// D^-p: the factor on the (possibly shifted) scene spectral radiance.
inline double spectral_factor(const ModeLaw& law, double doppler) {
  return std::pow(doppler, -law.spectral_power);
}
/// D^-q: the factor on the total radiance.
inline double total_factor(const ModeLaw& law, double doppler) {
  return std::pow(doppler, -law.total_power);
}

}  // namespace relrad
