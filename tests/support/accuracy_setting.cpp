// The setting keys of the accuracy benchmark, one table row each (accuracy_setting.hpp).
#include "accuracy_setting.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <sstream>
#include <string_view>
#include <vector>

namespace relrad {

namespace {

struct Key {
  const char* name;
  const char* help;
  std::function<void(AccuracySetting&, const std::string&)> apply;
  std::function<std::string()> default_text;
  /// The scene file's "solver" name of the same option (with_scene_settings), or null.
  const char* scene_name = nullptr;
};

template <typename T>
T parse_value(const std::string& key, const std::string& text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end)
    throw std::invalid_argument("setting " + key + ": \"" + text + "\" is not a valid number");
  if constexpr (std::is_floating_point_v<T>)
    if (!std::isfinite(value)) throw std::invalid_argument("setting " + key + ": not finite");
  return value;
}

bool parse_bool(const std::string& key, const std::string& text) {
  if (text == "1" || text == "true") return true;
  if (text == "0" || text == "false") return false;
  throw std::invalid_argument("setting " + key + ": \"" + text + "\" is not 0, 1, true or false");
}

template <typename T>
std::string to_text(T x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// A row that sets one SolverOptions field.
template <typename T>
Key solver_key(const char* name, const char* help, T SolverOptions::*field,
               const char* scene_name = nullptr) {
  return {name, help,
          [name, field](AccuracySetting& s, const std::string& v) {
            if constexpr (std::is_same_v<T, bool>)
              s.solver.*field = parse_bool(name, v);
            else
              s.solver.*field = parse_value<T>(name, v);
          },
          [field] { return to_text(SolverOptions{}.*field); }, scene_name};
}

// A row that sets one MeshingOptions field, replacing the scene's meshing.
template <typename T>
Key meshing_key(const char* name, const char* help, T MeshingOptions::*field) {
  return {name, help,
          [name, field](AccuracySetting& s, const std::string& v) {
            if (!s.meshing) s.meshing = MeshingOptions{};
            if constexpr (std::is_same_v<T, bool>)
              (*s.meshing).*field = parse_bool(name, v);
            else
              (*s.meshing).*field = parse_value<T>(name, v);
          },
          [] { return std::string("the scene's"); }};
}

const std::vector<Key>& keys() {
  static const std::vector<Key> table = {
      {"scene_solver", "0/1: start from the scene file's \"solver\" section, as relrad solve does",
       [](AccuracySetting& s, const std::string& v) { s.scene_solver = parse_bool("scene_solver", v); },
       [] { return std::string("0"); }},
      meshing_key("patch_count", "faces of the patch mesh (replaces the scene's meshing)",
                  &MeshingOptions::patch_count),
      meshing_key("sharp_angle_deg", "crease angle, degrees (replaces the scene's meshing)",
                  &MeshingOptions::sharp_angle_deg),
      meshing_key("grid", "0/1: structured grids for quadrilateral surfaces, else CGAL remeshing",
                  &MeshingOptions::grid),
      meshing_key("contacts", "0/1: planar surfaces meshed along the lines where others stand on them",
                  &MeshingOptions::contacts),
      solver_key("epsilon", "link refinement threshold (SolverOptions::refine_epsilon)",
                 &SolverOptions::refine_epsilon, "link_threshold"),
      solver_key("refine_epsilon", "the same as epsilon", &SolverOptions::refine_epsilon,
                 "link_threshold"),
      solver_key("emitter_epsilon", "link threshold of links from emitters (0: epsilon)",
                 &SolverOptions::emitter_epsilon, "emitter_link_threshold"),
      solver_key("shadow_rays", "shadow rays per link", &SolverOptions::shadow_rays),
      solver_key("refine_passes", "link refinement passes", &SolverOptions::refine_passes),
      solver_key("first_pass_factor", "epsilon factor of the first pass",
                 &SolverOptions::first_pass_factor),
      solver_key("variation_weighted", "0/1: variation-weighted link oracle",
                 &SolverOptions::variation_weighted),
      solver_key("tolerance", "stop when the residual power / emitted is below",
                 &SolverOptions::tolerance),
      solver_key("max_iterations", "iteration cap", &SolverOptions::max_iterations),
      solver_key("escape_rays", "escape rays per patch", &SolverOptions::escape_rays),
      solver_key("threads", "TBB threads, 0 = all cores", &SolverOptions::threads),
      solver_key("seed", "seed of the random streams", &SolverOptions::seed),
      solver_key("refine_rounds", "element subdivision rounds (0 = the meshing's patches)",
                 &SolverOptions::refine_rounds, "refine_rounds"),
      solver_key("element_epsilon", "threshold of the leaf-link variation estimate",
                 &SolverOptions::element_epsilon, "refine_jump"),
      solver_key("min_element_m", "no split below this bounding box diagonal, m",
                 &SolverOptions::min_element_m, "min_element_m"),
      solver_key("radiosity_weighted", "0/1: radiosity-weighted cluster links",
                 &SolverOptions::radiosity_weighted),
      solver_key("gradient_push", "0/1: push cluster irradiance along its kernel gradient",
                 &SolverOptions::gradient_push),
      solver_key("class_links", "0/1: clusters of a few normals link per normal class",
                 &SolverOptions::class_links),
      solver_key("visibility_epsilon", "split partly visible cluster links above this (0 off)",
                 &SolverOptions::visibility_epsilon),
      solver_key("open_push_rays", "rays per element for the open-fraction push (0 off)",
                 &SolverOptions::open_push_rays),
      solver_key("enclosure_scale", "push weights: open beyond this x the pushing cluster's radius (0 off)",
                 &SolverOptions::enclosure_scale),
      solver_key("spread_links", "receivers' link error x (1 + this x their push's unevenness) (0 off)",
                 &SolverOptions::spread_link_factor),
      solver_key("corner_gather", "0/1: vertex values from the elements' corner irradiances",
                 &SolverOptions::corner_gather),
      solver_key("penumbra_rays", "rays added to a partly blocked link (0 off)",
                 &SolverOptions::penumbra_rays),
      solver_key("heavy_link_rays", "rays added to a leaf link above 16x the link threshold (0 off)",
                 &SolverOptions::heavy_link_rays),
      solver_key("open_sampling", "0/1: cluster links' ray ends drawn by area x open fraction",
                 &SolverOptions::open_sampling),
      solver_key("kernel_visibility", "0/1: leaf links weight their shadow rays by the kernel",
                 &SolverOptions::kernel_weighted_visibility),
      solver_key("gradient_marks", "0/1: also split elements by their links' irradiance gradient",
                 &SolverOptions::gradient_marks),
      solver_key("area_links", "0/1: small receivers take coarser links (error x sqrt(area / mean patch area))",
                 &SolverOptions::area_weighted_links, "area_weighted_links"),
      solver_key("area_marks", "0/1: element jumps x sqrt(area / mean patch area)",
                 &SolverOptions::area_weighted_marks),
      solver_key("penumbra_marks", "0/1: also split elements with partly visible links of their own",
                 &SolverOptions::penumbra_marks),
      solver_key("round_epsilon_factor", "link threshold of the rounds before the last, x epsilon",
                 &SolverOptions::round_epsilon_factor),
      solver_key("split_levels", "most splits of one element per round (jump 4^(l-1) x the threshold: l)",
                 &SolverOptions::split_levels, "split_levels"),
  };
  return table;
}

}  // namespace

AccuracySetting parse_setting(const std::string& text) {
  AccuracySetting setting;
  setting.text = text;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("setting \"" + item + "\" is not key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    const auto& table = keys();
    const auto it = std::find_if(table.begin(), table.end(),
                                 [&](const Key& k) { return key == k.name; });
    if (it == table.end())
      throw std::invalid_argument("unknown setting \"" + key + "\"; known:\n" +
                                  setting_keys_help());
    it->apply(setting, value);
    setting.given.insert(key);
  }
  return setting;
}

SolverOptions AccuracySetting::solver_for(const SceneSolverSettings& file) const {
  if (!scene_solver) return solver;
  // Overridden: a key of the setting sets the same option (max_elements has no key).
  return with_scene_settings(solver, file, [this](const char* name) {
    return std::any_of(keys().begin(), keys().end(), [&](const Key& k) {
      return k.scene_name && std::string_view(k.scene_name) == name && given.count(k.name) > 0;
    });
  });
}

std::string setting_keys_help() {
  std::string out;
  for (const Key& k : keys())
    out += std::string("  ") + k.name + ": " + k.help + " (default " + k.default_text() + ")\n";
  return out;
}

}  // namespace relrad
