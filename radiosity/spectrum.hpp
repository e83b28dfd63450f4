// Spectral functions of wavelength, Mitsuba-style vocabulary: uniform, tabulated, blackbody, sRGB.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace relrad {

/// How a spectrum known only on [data_min_nm, data_max_nm] is extended outside that range.
/// Clamp: hold the end values; Zero: 0 outside; Error: the scene is rejected if the wavelength
/// grid needs values outside the data (checked at load, so evaluation never sees it).
enum class Extension { Clamp, Zero, Error };

const char* to_string(Extension e);

/// Planck's law: spectral radiance of a blackbody in W m^-2 sr^-1 nm^-1 at wavelength_nm, T in K.
double planck_radiance(double wavelength_nm, double temperature_k);

/// A spectral function of wavelength (nm). Its unit depends on its role: reflectance is
/// dimensionless, emission is emitted spectral radiance in W m^-2 sr^-1 nm^-1 (a diffuse emitter
/// of radiance L has exitance pi L). Value type, cheap to copy except for tables.
class Spectrum {
 public:
  enum class Kind { Uniform, Tabulated, Blackbody, Srgb };

  Spectrum() = default;
  /// The same value at every wavelength.
  static Spectrum uniform(double value);
  /// Piecewise-linear interpolation of (wavelengths_nm, values); wavelengths strictly increasing,
  /// at least one sample. Outside the samples: extension.
  static Spectrum tabulated(std::vector<double> wavelengths_nm, std::vector<double> values,
                            Extension extension);
  /// scale * Planck(lambda, temperature_k): absolute units W m^-2 sr^-1 nm^-1 when scale = 1.
  static Spectrum blackbody(double temperature_k, double scale = 1.0);
  /// A smooth reflectance whose colour under illuminant E is the linear sRGB triple (each in
  /// [0, 1]): sigmoid of a quadratic in wavelength (Jakob and Hanika 2019), fitted at load.
  /// Data range is the CIE range 360-830 nm; outside it, extension. The value at lambda is
  /// S(c0 t^2 + c1 t + c2), t = (lambda - 360) / 470, S(x) = 1/2 + x / (2 sqrt(1 + x^2)).
  /// Grey input (r == g == b, including 0 and 1) gives exactly that constant. Inputs outside
  /// [0, 1] are clamped (io rejects them before). The fit (Levenberg-Marquardt, continued from
  /// the grey of equal mean) reaches every colour of the cube tested, corners included, to
  /// 1e-13; a colour it cannot reach gets the closest fit found.
  static Spectrum srgb(double r, double g, double b, Extension extension);
  /// Rebuild an sRGB spectrum from its stored sigmoid coefficients (see coefficients()).
  static Spectrum srgb_from_coefficients(std::array<double, 3> c, std::array<double, 3> rgb,
                                         Extension extension);

  /// Value at wavelength_nm. Outside the data, Extension::Error evaluates like Clamp: io
  /// rejects scenes whose grid would need it, so that value is never used.
  double operator()(double wavelength_nm) const;
  /// Integral over [lo_nm, hi_nm] in value-units times nm: exact for uniform and tabulated,
  /// adaptive quadrature (relative error < 1e-9) for blackbody and sRGB.
  double integral(double lo_nm, double hi_nm) const;
  /// integral / (hi - lo).
  double average(double lo_nm, double hi_nm) const;

  Kind kind() const { return m_kind; }
  Extension extension() const { return m_extension; }
  /// True for spectra defined at every wavelength (uniform, blackbody).
  bool analytic() const;
  /// The range where the spectrum is known; (-inf, +inf) for analytic spectra.
  double data_min_nm() const;
  double data_max_nm() const;
  /// Smallest and largest value over the data (blackbody: over (0, inf)).
  double min_value() const;
  double max_value() const;

  /// A copy with every value multiplied by factor.
  Spectrum scaled(double factor) const;

  // Parameters, for serialisation and reports.
  double temperature_k() const { return m_temperature_k; }
  double scale() const { return m_scale; }
  double uniform_value() const { return m_value; }
  const std::vector<double>& table_nm() const { return m_nm; }
  const std::vector<double>& table_values() const { return m_values; }
  const std::array<double, 3>& coefficients() const { return m_coeff; }
  const std::array<double, 3>& rgb() const { return m_rgb; }
  /// One line for reports and file metadata, e.g. "blackbody 5762 K x 1 (analytic)".
  std::string describe() const;

 private:
  Kind m_kind = Kind::Uniform;
  Extension m_extension = Extension::Clamp;
  double m_value = 0.0;          // uniform
  double m_temperature_k = 0.0;  // blackbody
  double m_scale = 1.0;          // blackbody and sRGB
  std::vector<double> m_nm;      // tabulated
  std::vector<double> m_values;  // tabulated
  std::array<double, 3> m_coeff{};  // sRGB sigmoid polynomial in t = (lambda - 360) / 470
  std::array<double, 3> m_rgb{};
};

}  // namespace relrad
