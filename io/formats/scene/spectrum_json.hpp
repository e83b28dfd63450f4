// Spectra in scene JSON: numbers, named spectra and inline objects (uniform, tabulated inline or
// from CSV, blackbody, sRGB), with their extension policy and scaling. See io/formats/scene/scene_format.md.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/formats/json/json_checks.hpp"
#include "radiosity/spectrum.hpp"
#include "radiosity/wavelength_grid.hpp"

namespace relrad {

/// What a spectrum is used for; decides the checks on its values. Reflectance: dimensionless in
/// [0, 1]. Emission: emitted spectral radiance, W m^-2 sr^-1 nm^-1, >= 0.
enum class SpectrumRole { Reflectance, Emission };

/// A table read from a CSV file: the first column is wavelength in nm, each further column one
/// spectrum, named by the header row.
struct SpectrumTable {
  std::vector<std::string> columns;           ///< header names of the value columns
  std::vector<double> wavelengths_nm;         ///< strictly increasing
  std::vector<std::vector<double>> values;    ///< values[column][row]
};

/// Read a CSV spectrum table; problems are reported as file:line. nullopt if unusable.
std::optional<SpectrumTable> read_spectrum_csv(const std::filesystem::path& file,
                                               const std::string& display_name,
                                               Diagnostics& diagnostics);

/// Reads the spectra of one scene file. Named spectra come from the "spectra" section; a value
/// elsewhere may be a number (uniform), a name, or an inline spectrum object. Every spectrum that
/// needs extension is remembered, so that check_coverage can compare it with the grid later.
class SpectrumReader {
 public:
  /// base_dir: the scene file's folder, against which "file" paths are resolved.
  SpectrumReader(const JsonChecker& checker, std::filesystem::path base_dir);

  /// Read the "spectra" object: name -> spectrum object.
  void read_library(const JsonNode& spectra);
  /// A spectrum value at node for the given role; nullopt (after reporting) if invalid.
  std::optional<Spectrum> read(const JsonNode& node, SpectrumRole role);

  /// Error for each extend="error" spectrum whose data do not cover the grid, warning for each
  /// that is extrapolated by clamp or zero; warning for each named spectrum never used.
  void check_coverage(const WavelengthGrid& grid) const;

  /// Names of the library, sorted.
  std::vector<std::string> names() const;

 private:
  struct Named {
    std::optional<Spectrum> spectrum;  ///< nullopt if its definition had errors
    std::string pointer;
    bool has_luminance = false;
    bool used = false;
  };
  struct Defined {
    std::string label;
    std::string pointer;
    Spectrum spectrum;
  };

  std::optional<Spectrum> read_object(const JsonNode& node, bool& has_luminance);
  std::optional<Spectrum> read_tabulated(const JsonNode& node);
  std::optional<Spectrum> read_from_file(const JsonNode& node);
  std::optional<Spectrum> read_blackbody(const JsonNode& node);
  std::optional<Spectrum> read_srgb(const JsonNode& node);
  std::optional<Spectrum> apply_scaling(const JsonNode& node, Spectrum spectrum,
                                        bool& has_luminance);
  std::optional<Extension> read_extension(const JsonNode& node, const std::string& data_range);
  std::optional<Spectrum> use_named(const JsonNode& node, SpectrumRole role);
  bool check_role(const JsonNode& node, const Spectrum& spectrum, SpectrumRole role,
                  const std::string& what);
  const SpectrumTable* table(const JsonNode& node, const std::string& file);

  const JsonChecker& m_checker;
  std::filesystem::path m_base_dir;
  std::map<std::string, Named> m_named;
  std::vector<Defined> m_defined;
  std::map<std::string, std::optional<SpectrumTable>> m_tables;
};

}  // namespace relrad
