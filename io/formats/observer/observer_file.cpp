#include "io/formats/observer/observer_file.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "io/formats/json/json_checks.hpp"
#include "io/guards/input_file.hpp"
#include "mesh/geometric_range.hpp"

namespace relrad {

std::string fov_problem(double degrees) {
  if (degrees > 0.0 && degrees < 180.0) return "";
  return "must be in (0, 180) degrees, got " + format_number(degrees);
}

std::string spp_problem(double samples) {
  if (samples >= 1.0 && samples <= 65536.0 && std::floor(samples) == samples) return "";
  return "must be an integer in 1..65536, got " + format_number(samples);
}

std::string vector_problem(const Eigen::Vector3d& v) {
  return v.allFinite() ? "" : "values must be finite numbers";
}

std::string beta_problem(const Eigen::Vector3d& beta) {
  if (!beta.allFinite()) return "values must be finite numbers";
  if (!(beta.norm() < 1.0))
    return "|beta| must be < 1 (the speed of light is 1), got " + format_number(beta.norm());
  return "";
}

std::optional<std::uint64_t> parse_seed(std::string_view text) {
  if (text.empty() || text.front() < '0' || text.front() > '9') return std::nullopt;
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::string parse_size(const std::string& text, int& width, int& height) {
  long long w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra))
    return "must be WIDTHxHEIGHT, e.g. 640x480, got \"" + text + "\"";
  if (w < 1 || h < 1 || w > 32768 || h > 32768) return "each side must be in 1..32768, got " + text;
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  return "";
}

std::string sky_value_problem(const std::string& sky, double value) {
  if (sky == "uniform" && !(std::isfinite(value) && value >= 0.0))
    return "uniform sky radiance must be finite and >= 0 W m^-2 sr^-1 nm^-1, got " +
           format_number(value);
  if (sky == "blackbody" && !(std::isfinite(value) && value > 0.0))
    return "blackbody sky temperature must be finite and > 0 K, got " + format_number(value);
  return "";
}

namespace {

Eigen::Vector3d to_vector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

/// Reads the members of the observer object root into spec, checking each with its rule.
void read_members(const JsonChecker& check, const JsonNode& root, CameraSpec& spec) {
  auto vec = [&](const char* key, Eigen::Vector3d& out) {
    const auto v = check.vec3(root, key, false);
    if (v) out = to_vector(*v);
    return v.has_value();
  };
  // Points (m) must lie inside the geometric range: rays start there (Embree, single precision).
  auto point = [&](const char* key, Eigen::Vector3d& out) {
    if (!vec(key, out)) return false;
    const std::string why = point_range_problem(out);
    if (!why.empty()) check.error(std::string("/") + key, why);
    return why.empty();
  };
  point("position", spec.position_m);
  if (vec("beta", spec.beta))
    if (const std::string p = beta_problem(spec.beta); !p.empty()) check.error("/beta", p);
  Eigen::Vector3d target;
  if (point("look_at", target)) spec.look_at_m = target;
  vec("forward", spec.forward);
  vec("up", spec.up);
  if (const auto fov = check.number(root, "fov_deg", false)) {
    spec.vertical_fov_deg = *fov;
    if (const std::string p = fov_problem(*fov); !p.empty()) check.error("/fov_deg", p);
  }
  if (const auto size = check.string(root, "size", false))
    if (const std::string p = parse_size(*size, spec.width, spec.height); !p.empty())
      check.error("/size", p);
  if (const auto spp = check.number(root, "spp", false)) {
    if (const std::string p = spp_problem(*spp); !p.empty()) check.error("/spp", p);
    else spec.samples_per_pixel = static_cast<int>(*spp);
  }
  if (const auto seed = check.member(root, "seed", false)) {
    // The number's own text, so that the file and --seed go through one parser.
    if (const auto value = parse_seed((*seed)->dump())) spec.seed = *value;
    else check.error("/seed", std::string(seed_rule) + ", got " + (*seed)->dump());
  }
}

}  // namespace

ObserverFile read_observer_text(std::string_view text, const std::string& name, CameraSpec& spec,
                                Diagnostics& diagnostics) {
  ObserverFile file{name, {}};
  const auto root_value = parse_json_text(text, name, diagnostics);
  if (!root_value) return file;
  const JsonChecker check(name, diagnostics);
  const JsonNode root{&*root_value, ""};
  if (!check.expect_object(root)) return file;
  check.check_keys(root, {"position", "beta", "look_at", "forward", "up", "fov_deg", "size", "spp",
                          "seed"});
  for (const auto& [key, value] : root_value->items()) file.keys.insert(key);
  read_members(check, root, spec);
  return file;
}

ObserverFile read_observer_file(const std::filesystem::path& file, CameraSpec& spec) {
  Diagnostics d;
  const std::string name = file.string();
  const auto text = read_input_file(file, name, max_json_file_bytes, "observer file", d);
  ObserverFile result{name, {}};
  if (text) result = read_observer_text(*text, name, spec, d);
  if (d.has_errors()) throw InputError(d);
  return result;
}

}  // namespace relrad
