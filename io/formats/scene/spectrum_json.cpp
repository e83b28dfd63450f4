#include "io/formats/scene/spectrum_json.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "io/guards/input_file.hpp"
#include "radiosity/cie.hpp"

namespace relrad {

namespace {

const std::vector<std::string> spectrum_types = {"uniform", "tabulated", "blackbody", "srgb"};
const std::vector<std::string> extension_names = {"clamp", "zero", "error"};

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\"");
  if (first == std::string_view::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\"");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

std::optional<double> parse_double(const std::string& text) {
  double x = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), x);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) return std::nullopt;
  return x;
}

std::string range_text(double lo, double hi) {
  return format_number(lo) + "-" + format_number(hi) + " nm";
}

std::string grid_text(double lo, double hi) {
  // Grid ends are irrational (360 k): one decimal is enough to read them.
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << lo << "-" << hi << " nm";
  return out.str();
}

}  // namespace

std::optional<SpectrumTable> read_spectrum_csv(const std::filesystem::path& file,
                                               const std::string& display_name,
                                               Diagnostics& diagnostics) {
  const auto bytes = read_input_file(file, display_name, max_csv_file_bytes, "spectrum file",
                                     diagnostics);
  if (!bytes) return std::nullopt;
  std::istringstream in(*bytes);
  SpectrumTable table;
  std::string line;
  const int errors_before = diagnostics.error_count();
  bool have_header = false;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string stripped = trim(line);
    if (stripped.empty() || stripped[0] == '#') continue;
    const std::vector<std::string> fields = split_csv_line(line);
    const std::string place = std::to_string(number);
    if (!have_header) {
      if (fields.size() < 2) {
        diagnostics.error(display_name, place,
                          "the header row must name a wavelength column and at least one value "
                          "column, got " + std::to_string(fields.size()) + " column(s)");
        return std::nullopt;
      }
      table.columns.assign(fields.begin() + 1, fields.end());
      table.values.resize(table.columns.size());
      have_header = true;
      continue;
    }
    if (fields.size() != table.columns.size() + 1) {
      diagnostics.error(display_name, place,
                        "expected " + std::to_string(table.columns.size() + 1) +
                            " comma-separated fields, got " + std::to_string(fields.size()));
      continue;
    }
    std::vector<double> row;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto x = parse_double(fields[i]);
      if (!x || !std::isfinite(*x)) {
        diagnostics.error(display_name, place,
                          "field " + std::to_string(i + 1) + " is not a finite number: \"" +
                              fields[i] + "\"");
      }
      row.push_back(x.value_or(0.0));
    }
    if (row[0] <= 0.0 || (!table.wavelengths_nm.empty() && row[0] <= table.wavelengths_nm.back()))
      diagnostics.error(display_name, place,
                        "wavelengths must be positive and strictly increasing, got " +
                            format_number(row[0]) + " nm");
    table.wavelengths_nm.push_back(row[0]);
    for (std::size_t c = 0; c < table.columns.size(); ++c) table.values[c].push_back(row[c + 1]);
  }
  if (have_header && table.wavelengths_nm.empty())
    diagnostics.error(display_name, "", "no data rows after the header");
  if (!have_header) diagnostics.error(display_name, "", "empty spectrum file (no header row)");
  if (diagnostics.error_count() > errors_before) return std::nullopt;
  return table;
}

SpectrumReader::SpectrumReader(const JsonChecker& checker, std::filesystem::path base_dir)
    : m_checker(checker), m_base_dir(std::move(base_dir)) {}

void SpectrumReader::read_library(const JsonNode& spectra) {
  if (!m_checker.expect_object(spectra)) return;
  for (const auto& [name, value] : spectra->items()) {
    const JsonNode node{&value, pointer_append(spectra.pointer, name)};
    Named named;
    named.pointer = node.pointer;
    if (value.is_number()) {
      if (const auto x = m_checker.as_number(node)) named.spectrum = Spectrum::uniform(*x);
    } else if (m_checker.expect_object(node)) {
      named.spectrum = read_object(node, named.has_luminance);
      if (named.spectrum && !named.spectrum->analytic())
        m_defined.push_back({"spectrum \"" + name + "\"", node.pointer, *named.spectrum});
    }
    m_named[name] = std::move(named);
  }
}

std::vector<std::string> SpectrumReader::names() const {
  std::vector<std::string> out;
  for (const auto& [name, named] : m_named) out.push_back(name);
  return out;
}

std::optional<Spectrum> SpectrumReader::read(const JsonNode& node, SpectrumRole role) {
  if (node->is_number()) {
    const auto x = m_checker.as_number(node);
    if (!x) return std::nullopt;
    const Spectrum s = Spectrum::uniform(*x);
    return check_role(node, s, role, "the value") ? std::optional(s) : std::nullopt;
  }
  if (node->is_string()) return use_named(node, role);
  if (!node->is_object()) {
    m_checker.error(node.pointer, "must be a number, a spectrum name or a spectrum object, got " +
                                      json_type_phrase(*node));
    return std::nullopt;
  }
  bool has_luminance = false;
  auto spectrum = read_object(node, has_luminance);
  if (!spectrum) return std::nullopt;
  if (has_luminance && role == SpectrumRole::Reflectance) {
    m_checker.error(pointer_append(node.pointer, "luminance_cd_m2"),
                    "luminance_cd_m2 applies to emission only, not to a reflectance");
    return std::nullopt;
  }
  if (!spectrum->analytic()) m_defined.push_back({"the spectrum", node.pointer, *spectrum});
  return check_role(node, *spectrum, role, "the spectrum") ? spectrum : std::nullopt;
}

std::optional<Spectrum> SpectrumReader::use_named(const JsonNode& node, SpectrumRole role) {
  const std::string name = node->get<std::string>();
  const auto it = m_named.find(name);
  if (it == m_named.end()) {
    m_checker.error(node.pointer,
                    "unknown spectrum \"" + name + "\"" + did_you_mean(name, names()) +
                        (m_named.empty() ? " (the scene has no \"spectra\" section)" : ""));
    return std::nullopt;
  }
  it->second.used = true;
  if (!it->second.spectrum) return std::nullopt;  // its definition was already reported
  if (it->second.has_luminance && role == SpectrumRole::Reflectance) {
    m_checker.error(node.pointer, "spectrum \"" + name +
                                      "\" has luminance_cd_m2, which applies to emission only, "
                                      "but is used as a reflectance");
    return std::nullopt;
  }
  const std::string what = "spectrum \"" + name + "\"";
  return check_role(node, *it->second.spectrum, role, what) ? it->second.spectrum : std::nullopt;
}

bool SpectrumReader::check_role(const JsonNode& node, const Spectrum& spectrum, SpectrumRole role,
                                const std::string& what) {
  const double lo = spectrum.min_value(), hi = spectrum.max_value();
  if (role == SpectrumRole::Reflectance && (lo < 0.0 || hi > 1.0)) {
    m_checker.error(node.pointer, "a reflectance must be in [0, 1] at every wavelength, but " +
                                      what + " ranges over [" + format_number(lo) + ", " +
                                      format_number(hi) + "]");
    return false;
  }
  if (role == SpectrumRole::Emission && lo < 0.0) {
    m_checker.error(node.pointer, "emission must be >= 0 at every wavelength, but " + what +
                                      " goes down to " + format_number(lo));
    return false;
  }
  return true;
}

std::optional<Spectrum> SpectrumReader::read_object(const JsonNode& node, bool& has_luminance) {
  const auto type = m_checker.choice(node, "type", true, spectrum_types);
  if (!type) return std::nullopt;
  std::optional<Spectrum> spectrum;
  if (*type == "uniform") {
    m_checker.check_keys(node, {"type", "value", "scale", "luminance_cd_m2"});
    if (const auto x = m_checker.number(node, "value", true)) spectrum = Spectrum::uniform(*x);
  } else if (*type == "tabulated") {
    m_checker.check_keys(node, {"type", "wavelengths_nm", "values", "file", "column", "extend",
                                "scale", "luminance_cd_m2"});
    spectrum = node->contains("file") ? read_from_file(node)
                                      : read_tabulated(node);
  } else if (*type == "blackbody") {
    m_checker.check_keys(node, {"type", "temperature_k", "scale", "luminance_cd_m2"});
    spectrum = read_blackbody(node);
  } else {
    m_checker.check_keys(node, {"type", "rgb", "extend", "scale", "luminance_cd_m2"});
    spectrum = read_srgb(node);
  }
  if (!spectrum) return std::nullopt;
  return apply_scaling(node, *spectrum, has_luminance);
}

std::optional<Extension> SpectrumReader::read_extension(const JsonNode& node,
                                                        const std::string& data_range) {
  if (!node->contains("extend")) {
    m_checker.error(node.pointer,
                    "missing key \"extend\": this spectrum is known on " + data_range +
                        " only; say how it is extended outside: \"clamp\" (hold the end values), "
                        "\"zero\", or \"error\" (reject the scene if the wavelength grid reaches "
                        "outside)");
    return std::nullopt;
  }
  const auto name = m_checker.choice(node, "extend", true, extension_names);
  if (!name) return std::nullopt;
  if (*name == "clamp") return Extension::Clamp;
  return *name == "zero" ? Extension::Zero : Extension::Error;
}

std::optional<Spectrum> SpectrumReader::read_tabulated(const JsonNode& node) {
  if (node->contains("column"))
    m_checker.error(pointer_append(node.pointer, "column"), "\"column\" needs \"file\"");
  const auto nm = m_checker.numbers(node, "wavelengths_nm", true);
  const auto values = m_checker.numbers(node, "values", true);
  if (!nm || !values) return std::nullopt;
  if (nm->size() != values->size()) {
    m_checker.error(pointer_append(node.pointer, "values"),
                    "must have as many entries as \"wavelengths_nm\" (" +
                        std::to_string(nm->size()) + "), got " + std::to_string(values->size()));
    return std::nullopt;
  }
  for (std::size_t i = 0; i < nm->size(); ++i) {
    if ((*nm)[i] > 0.0 && (i == 0 || (*nm)[i] > (*nm)[i - 1])) continue;
    m_checker.error(pointer_append(pointer_append(node.pointer, "wavelengths_nm"), i),
                    "wavelengths must be positive and strictly increasing, got " +
                        format_number((*nm)[i]));
    return std::nullopt;
  }
  const auto extension = read_extension(node, range_text(nm->front(), nm->back()));
  if (!extension) return std::nullopt;
  return Spectrum::tabulated(*nm, *values, *extension);
}

const SpectrumTable* SpectrumReader::table(const JsonNode& node, const std::string& file) {
  const std::filesystem::path path = (m_base_dir / file).lexically_normal();
  auto it = m_tables.find(path.string());
  if (it == m_tables.end()) {
    std::optional<SpectrumTable> loaded;
    if (const std::string problem = input_file_problem(path, max_csv_file_bytes, "spectrum file");
        !problem.empty()) {
      m_checker.error(pointer_append(node.pointer, "file"),
                      "cannot open spectrum file \"" + file + "\": " + named_file_problem(problem));
    } else {
      loaded = read_spectrum_csv(path, path.string(), m_checker.diagnostics());
    }
    it = m_tables.emplace(path.string(), std::move(loaded)).first;
  }
  return it->second ? &*it->second : nullptr;
}

std::optional<Spectrum> SpectrumReader::read_from_file(const JsonNode& node) {
  for (const char* key : {"wavelengths_nm", "values"})
    if (node->contains(key))
      m_checker.error(pointer_append(node.pointer, key),
                      "give either \"file\" or inline \"wavelengths_nm\" and \"values\", not both");
  const auto file = m_checker.string(node, "file", true);
  if (!file) return std::nullopt;
  const SpectrumTable* t = table(node, *file);
  if (!t) return std::nullopt;
  std::size_t column = 0;
  if (const auto name = m_checker.string(node, "column", t->columns.size() > 1)) {
    const auto it = std::find(t->columns.begin(), t->columns.end(), *name);
    if (it == t->columns.end()) {
      std::string list;
      for (const std::string& c : t->columns) list += (list.empty() ? "\"" : ", \"") + c + "\"";
      m_checker.error(pointer_append(node.pointer, "column"),
                      "no column \"" + *name + "\" in \"" + *file + "\" (columns: " + list + ")" +
                          did_you_mean(*name, t->columns));
      return std::nullopt;
    }
    column = static_cast<std::size_t>(it - t->columns.begin());
  } else if (t->columns.size() > 1) {
    return std::nullopt;
  }
  const auto extension =
      read_extension(node, range_text(t->wavelengths_nm.front(), t->wavelengths_nm.back()));
  if (!extension) return std::nullopt;
  return Spectrum::tabulated(t->wavelengths_nm, t->values[column], *extension);
}

std::optional<Spectrum> SpectrumReader::read_blackbody(const JsonNode& node) {
  const auto t = m_checker.number(node, "temperature_k", true, positive());
  if (!t) return std::nullopt;
  return Spectrum::blackbody(*t);
}

std::optional<Spectrum> SpectrumReader::read_srgb(const JsonNode& node) {
  const auto rgb_node = m_checker.member(node, "rgb", true);
  std::optional<std::array<double, 3>> rgb;
  if (rgb_node) rgb = m_checker.as_vec3(*rgb_node);
  bool ok = rgb.has_value();
  for (std::size_t i = 0; rgb && i < 3; ++i) {
    if ((*rgb)[i] >= 0.0 && (*rgb)[i] <= 1.0) continue;
    m_checker.error(pointer_append(rgb_node->pointer, i),
                    "linear sRGB components must be in [0, 1], got " + format_number((*rgb)[i]));
    ok = false;
  }
  const auto extension = read_extension(node, range_text(cie_min_nm, cie_max_nm));
  if (!ok || !extension) return std::nullopt;
  return Spectrum::srgb((*rgb)[0], (*rgb)[1], (*rgb)[2], *extension);
}

std::optional<Spectrum> SpectrumReader::apply_scaling(const JsonNode& node, Spectrum spectrum,
                                                      bool& has_luminance) {
  has_luminance = node->contains("luminance_cd_m2");
  if (has_luminance && node->contains("scale")) {
    m_checker.error(node.pointer, "give either \"scale\" or \"luminance_cd_m2\", not both");
    return std::nullopt;
  }
  if (const auto s = m_checker.number(node, "scale", false, non_negative()))
    return spectrum.scaled(*s);
  if (node->contains("scale")) return std::nullopt;
  if (!has_luminance) return spectrum;
  const auto target = m_checker.number(node, "luminance_cd_m2", true, positive());
  if (!target) return std::nullopt;
  const double unit = spectrum_luminance(spectrum);
  if (!(unit > 0.0)) {
    m_checker.error(pointer_append(node.pointer, "luminance_cd_m2"),
                    "cannot scale to a luminance: the unscaled spectrum has luminance " +
                        format_number(unit) + " cd/m^2 (nothing in 360-830 nm)");
    return std::nullopt;
  }
  return spectrum.scaled(*target / unit);
}

void SpectrumReader::check_coverage(const WavelengthGrid& grid) const {
  const double lo = grid.min_nm(), hi = grid.max_nm();
  for (const Defined& d : m_defined) {
    const Spectrum& s = d.spectrum;
    if (s.data_min_nm() <= lo && s.data_max_nm() >= hi) continue;
    const std::string data = range_text(s.data_min_nm(), s.data_max_nm());
    if (s.extension() == Extension::Error) {
      m_checker.error(d.pointer, d.label + " is known on " + data +
                                     " only, but the wavelength grid spans " + grid_text(lo, hi) +
                                     " and its extend is \"error\"");
    } else {
      m_checker.warning(d.pointer, "extrapolated spectrum: " + d.label +
                                       " is known on " + data + " only and is extended by \"" +
                                       to_string(s.extension()) + "\" over the grid's " +
                                       grid_text(lo, hi));
    }
  }
  for (const auto& [name, named] : m_named)
    if (!named.used) m_checker.warning(named.pointer, "spectrum \"" + name + "\" is never used");
}

}  // namespace relrad
