// Scene files: the document, wavelength grid, meshing and materials (shapes: scene_shapes.cpp).
#include "io/formats/scene/scene_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "io/formats/scene/scene_reader_detail.hpp"
#include "io/guards/input_file.hpp"
#include "radiosity/solver.hpp"
#include "mesh/geometric_range.hpp"

namespace relrad {

namespace detail {

void SceneReader::read(const nlohmann::json& root_value, Scene& scene) {
  const JsonNode root{&root_value, ""};
  if (!m_checker.expect_object(root)) return;
  m_checker.check_keys(root, {"format_version", "description", "wavelengths", "meshing",
                              "solver", "spectra", "materials", "shapes"});
  read_version(root);
  m_checker.string(root, "description", false);
  scene.grid = read_grid(root);
  scene.max_beta = scene.grid.max_beta_supported();
  const MeshingChoice meshing = apply_meshing_override(read_meshing(root));
  scene.solver = read_solver(root);
  if (const auto spectra = m_checker.member(root, "spectra", false))
    m_spectra.read_library(*spectra);
  read_materials(root, scene);
  read_shapes(root);
  m_spectra.check_coverage(scene.grid);
  check_emitters(scene);
  if (m_checker.diagnostics().has_errors()) return;

  const double patches = check_patch_estimate(meshing);
  if (m_checker.diagnostics().has_errors()) return;
  if (m_limits.before_meshing) m_limits.before_meshing(patches, scene.grid.bins());
  std::vector<Surface> surfaces = make_surfaces(meshing);
  if (m_checker.diagnostics().has_errors()) return;
  for (Surface& surface : surfaces) surface.emits = scene.materials[surface.material].emission.has_value();
  check_mesh_range(surfaces);
  if (m_checker.diagnostics().has_errors()) return;
  try {
    MeshingOptions options = meshing.options;
    options.progress = m_meshing_progress;
    scene.mesh = build_patch_mesh(std::move(surfaces), scene.meshing, options);
  } catch (const std::exception& e) {
    m_checker.error("/shapes", std::string("meshing failed: ") + e.what());
    return;
  }
  for (const std::string& w : scene.meshing.warnings) m_checker.warning("", "meshing: " + w);
  if (scene.mesh.face_count() == 0) m_checker.error("/shapes", "meshing produced no patches");
  else {
    check_patch_range(scene.mesh);  // NaN or Inf areas and normals are errors, never "OK"
    if (!m_checker.diagnostics().has_errors()) check_light_paths(scene);
  }
}

// Before meshing (OpenMesh, CGAL): the scene at least min_extent_m across and every surface at
// least min_edge_fraction of the scene's scale (smaller ones collapse in single precision, and
// OpenMesh's clean-up aborts on meshes of 1e-200 m). Points were checked as they were read.
void SceneReader::check_mesh_range(const std::vector<Surface>& surfaces) {
  std::vector<Eigen::AlignedBox3d> bounds;
  Eigen::AlignedBox3d scene;
  for (const Surface& s : surfaces) {
    bounds.push_back(mesh_bounds(s.mesh));
    if (!bounds.back().isEmpty()) scene.extend(bounds.back());
  }
  if (const std::string why = scene_range_problem(scene); !why.empty()) {
    m_checker.error("/shapes", why + " (" + GeometricRange::describe() + ")");
    return;
  }
  const double scale = range_scale_m(scene);
  for (std::size_t i = 0; i < surfaces.size(); ++i)
    if (const std::string why = surface_range_problem(bounds[i], scale); !why.empty())
      m_checker.error(m_pending[i].pointer, "surface \"" + m_pending[i].name + "\": " + why);
}

// After meshing: what the solver and Embree will see (areas, normals, edges, all finite).
void SceneReader::check_patch_range(const PatchMesh& mesh) {
  for (const MeshRangeProblem& p : patch_mesh_range_problems(mesh)) {
    if (p.surface < 0 || p.surface >= static_cast<int>(m_pending.size()))
      m_checker.error("/shapes", "the meshed scene: " + p.message);
    else
      m_checker.error(m_pending[p.surface].pointer,
                      "surface \"" + m_pending[p.surface].name + "\" as meshed: " + p.message);
  }
}

void SceneReader::read_version(const JsonNode& root) {
  const auto version = m_checker.integer(root, "format_version", false);
  if (!root->contains("format_version")) {
    m_checker.error("", "missing key \"format_version\" (this relrad reads version " +
                            std::to_string(scene_format_version) + ")");
  } else if (version && *version != scene_format_version) {
    m_checker.error("/format_version", "unsupported format_version " + std::to_string(*version) +
                                           "; this relrad reads version " +
                                           std::to_string(scene_format_version));
  }
}

WavelengthGrid SceneReader::read_grid(const JsonNode& root) {
  const WavelengthGrid fallback = WavelengthGrid::for_max_beta(0.9);
  const auto node = m_checker.member(root, "wavelengths", false);
  if (!node) return fallback;
  if (!m_checker.expect_object(*node)) return fallback;
  m_checker.check_keys(*node, {"max_beta", "min_nm", "max_nm", "bins"});
  // 0: the default width over the range (default_bins).
  const int bins = m_checker.integer(*node, "bins", false, between(1, max_bin_count)).value_or(0);
  const bool explicit_range = (*node)->contains("min_nm") || (*node)->contains("max_nm");
  if (explicit_range && (*node)->contains("max_beta")) {
    m_checker.error(node->pointer, "give either \"max_beta\" or \"min_nm\" and \"max_nm\"");
    return fallback;
  }
  if (!explicit_range) {
    const auto beta = m_checker.number(*node, "max_beta", false, between(0.0, 1.0, false));
    if (!beta && (*node)->contains("max_beta")) return fallback;
    return WavelengthGrid::for_max_beta(beta.value_or(0.9), bins);
  }
  const auto lo = m_checker.number(*node, "min_nm", true, positive());
  const auto hi = m_checker.number(*node, "max_nm", true, positive());
  if (!lo || !hi) return fallback;
  if (*lo >= *hi) {
    m_checker.error(pointer_append(node->pointer, "max_nm"),
                    "must be > min_nm (" + format_number(*lo) + "), got " + format_number(*hi));
    return fallback;
  }
  const WavelengthGrid grid(*lo, *hi, bins > 0 ? bins : default_bins(*lo, *hi));
  if (*lo > observer_min_nm || *hi < observer_max_nm)
    m_checker.warning(node->pointer,
                      "the grid " + format_number(*lo) + "-" + format_number(*hi) +
                          " nm does not contain the observer window 360-830 nm: colours will "
                          "miss part of the spectrum even at rest");
  return grid;
}

MeshingChoice SceneReader::read_meshing(const JsonNode& root) {
  MeshingChoice choice;
  choice.options.patch_count = m_limits.default_patch_count;
  const auto node = m_checker.member(root, "meshing", false);
  if (!node || !m_checker.expect_object(*node)) return choice;
  m_checker.check_keys(*node, {"patch_size", "patch_count", "sharp_angle_deg"});
  if ((*node)->contains("patch_size") && (*node)->contains("patch_count"))
    m_checker.error(node->pointer, "give either \"patch_size\" or \"patch_count\", not both");
  if (const auto size = m_checker.number(*node, "patch_size", false, non_negative())) {
    choice.patch_size_m = *size;
    choice.options.patch_count = 0;
  }
  if (const auto count = m_checker.integer(*node, "patch_count", false, between(1, m_limits.max_patch_count)))
    choice.options.patch_count = *count;
  if (const auto angle = m_checker.number(*node, "sharp_angle_deg", false, between(0.0, 180.0)))
    choice.options.sharp_angle_deg = *angle;
  return choice;
}

SceneSolverSettings SceneReader::read_solver(const JsonNode& root) {
  SceneSolverSettings settings;
  const auto node = m_checker.member(root, "solver", false);
  if (!node || !m_checker.expect_object(*node)) return settings;
  m_checker.check_keys(*node, {"link_threshold", "emitter_link_threshold", "refine_rounds",
                               "refine_jump", "split_levels", "min_element_m", "max_elements",
                               "area_weighted_links"});
  auto range = [](SettingRange r) { return between(r.min, r.max); };
  settings.link_threshold = m_checker.number(*node, "link_threshold", false, range(link_threshold_range));
  settings.emitter_link_threshold =
      m_checker.number(*node, "emitter_link_threshold", false, range(link_threshold_range));
  settings.refine_rounds = m_checker.integer(*node, "refine_rounds", false, range(refine_rounds_range));
  settings.refine_jump = m_checker.number(*node, "refine_jump", false, range(refine_jump_range));
  settings.split_levels = m_checker.integer(*node, "split_levels", false, range(split_levels_range));
  settings.min_element_m = m_checker.number(*node, "min_element_m", false, range(min_element_range_m));
  settings.max_elements = m_checker.integer(*node, "max_elements", false, range(max_elements_range));
  settings.area_weighted_links = m_checker.boolean(*node, "area_weighted_links", false);
  return settings;
}

// The caller's meshing in place of the file's (which read_meshing has checked all the same).
MeshingChoice SceneReader::apply_meshing_override(MeshingChoice file_choice) {
  if (!m_meshing_override) return file_choice;
  const MeshingOptions& o = *m_meshing_override;
  if (o.patch_count < 0 || o.patch_count > m_limits.max_patch_count)
    m_checker.error("/meshing", "overridden patch_count " + std::to_string(o.patch_count) +
                                    " is outside [0, " + std::to_string(m_limits.max_patch_count) + "]");
  if (!(o.sharp_angle_deg >= 0.0 && o.sharp_angle_deg <= 180.0))
    m_checker.error("/meshing", "overridden sharp_angle_deg " + format_number(o.sharp_angle_deg) +
                                    " is outside [0, 180]");
  MeshingChoice choice;
  choice.options = o;
  return choice;
}

void SceneReader::read_materials(const JsonNode& root, Scene& scene) {
  const auto node = m_checker.member(root, "materials", true);
  if (!node || !m_checker.expect_object(*node)) return;
  if ((*node)->empty()) m_checker.error(node->pointer, "must define at least one material");
  for (const auto& [name, value] : (*node)->items()) {
    const JsonNode m{&value, pointer_append(node->pointer, name)};
    m_material_index[name] = static_cast<int>(scene.materials.size());
    m_material_used.push_back(false);
    m_material_pointer.push_back(m.pointer);
    Material material;
    material.name = name;
    if (m_checker.expect_object(m)) {
      m_checker.check_keys(m, {"reflectance", "emission"});
      if (const auto r = m_checker.member(m, "reflectance", true))
        material.reflectance = m_spectra.read(*r, SpectrumRole::Reflectance)
                                   .value_or(Spectrum::uniform(0.0));
      if (const auto e = m_checker.member(m, "emission", false))
        material.emission = m_spectra.read(*e, SpectrumRole::Emission);
    }
    scene.materials.push_back(std::move(material));
  }
}

std::optional<int> SceneReader::material_ref(const JsonNode& node) {
  if (!node->is_string()) {
    m_checker.error(node.pointer, "must be a material name, got " + json_type_phrase(*node));
    return std::nullopt;
  }
  const std::string name = node->get<std::string>();
  const auto it = m_material_index.find(name);
  if (it == m_material_index.end()) {
    std::vector<std::string> names;
    for (const auto& [n, i] : m_material_index) names.push_back(n);
    m_checker.error(node.pointer, "unknown material \"" + name + "\"" + did_you_mean(name, names));
    return std::nullopt;
  }
  m_material_used[it->second] = true;
  return it->second;
}

std::vector<Surface> SceneReader::make_surfaces(const MeshingChoice& meshing) {
  double total_area = 0.0;
  for (const PendingSurface& p : m_pending) total_area += p.area_m2;
  const bool by_count = meshing.options.patch_count > 0;
  const double common_edge = by_count ? edge_for_patch_count(total_area, meshing.options.patch_count)
                                      : meshing.patch_size_m;
  std::vector<Surface> surfaces;
  for (PendingSurface& p : m_pending) {
    // Curved shapes need an edge even when input triangles are kept: a 32-gon per great circle.
    double edge = p.patch_size_m > 0 ? p.patch_size_m : common_edge;
    if (!(edge > 0.0)) edge = std::sqrt(p.area_m2) / 16.0;
    const double stretch = p.transform.linear().colwise().norm().maxCoeff();
    Surface surface;
    surface.name = p.name;
    surface.material = p.material;
    surface.target_edge_m = p.patch_size_m > 0 ? p.patch_size_m : (by_count ? 0.0 : common_edge);
    surface.mesh = p.make(edge / stretch);
    transform_mesh(surface.mesh, p.transform);
    transformed_in_range(p, surface.mesh);
    surfaces.push_back(std::move(surface));
  }
  return surfaces;
}

// Refuse, before any triangle is made, a patch_size so small for the shapes' area that meshing
// alone would exhaust memory (a 1 m sphere at 0.1 mm edges is 1.5e9 patches): the same limit as
// "patch_count" allows. An equilateral triangle of edge e has area sqrt(3)/4 e^2.
// Returns the patches meshing will make (about), for the memory guard.
double SceneReader::check_patch_estimate(const MeshingChoice& meshing) {
  const double per_patch = std::sqrt(3.0) / 4.0;  // m^2 per patch of unit edge
  double global_patches = 0.0, total = 0.0;
  for (const PendingSurface& p : m_pending) {
    if (p.patch_size_m > 0.0 || meshing.patch_size_m > 0.0 || meshing.options.patch_count > 0)
      continue;
    total += p.input_faces;  // input triangles kept as they are
  }
  if (meshing.options.patch_count > 0 && meshing.patch_size_m <= 0.0) {
    bool own = false;
    for (const PendingSurface& p : m_pending) own = own || p.patch_size_m > 0.0;
    if (!own) return meshing.options.patch_count;  // patch_count sets the total itself
    total += meshing.options.patch_count;
  }
  for (const PendingSurface& p : m_pending) {
    if (p.patch_size_m > 0.0) {
      const double n = p.area_m2 / (per_patch * p.patch_size_m * p.patch_size_m);
      total += n;
      if (n > m_limits.max_patch_count)
        m_checker.error(pointer_append(p.pointer, "patch_size"),
                        "patch_size " + format_number(p.patch_size_m) + " m would make about " +
                            format_number(std::round(n)) + " patches of this shape (at most " +
                            format_number(m_limits.max_patch_count) + "): raise it");
    } else if (meshing.patch_size_m > 0.0) {
      global_patches += p.area_m2 / (per_patch * meshing.patch_size_m * meshing.patch_size_m);
    }
  }
  total += global_patches;
  if (global_patches > m_limits.max_patch_count)
    m_checker.error("/meshing/patch_size",
                    "patch_size " + format_number(meshing.patch_size_m) + " m would make about " +
                        format_number(std::round(global_patches)) + " patches (at most " +
                        format_number(m_limits.max_patch_count) + "): raise it or use patch_count");
  else if (total > m_limits.max_patch_count && !m_checker.diagnostics().has_errors())
    m_checker.error("/meshing", "the shapes' patch sizes would make about " +
                                    format_number(std::round(total)) + " patches (at most " +
                                    format_number(m_limits.max_patch_count) + "): raise them");
  return total;
}

void SceneReader::check_emitters(const Scene& scene) {
  bool any_emitter = false;
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    if (!m_material_used[i]) {
      m_checker.warning(m_material_pointer[i],
                        "material \"" + scene.materials[i].name + "\" is not used by any shape");
      continue;
    }
    const auto& e = scene.materials[i].emission;
    if (e && e->max_value() > 0.0) any_emitter = true;
  }
  if (!any_emitter && !m_checker.diagnostics().has_errors())
    m_checker.warning("/materials", "no shape has an emitting material: the result will be black");
}

}  // namespace detail

std::string fnv1a_hex(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;  // FNV-1a 64 offset basis and prime
  for (unsigned char c : bytes) hash = (hash ^ c) * 0x100000001b3ULL;
  std::ostringstream out;
  out << std::hex;
  out.width(16);
  out.fill('0');
  out << hash;
  return out.str();
}

namespace {

Scene load_text(std::string_view text, const std::string& display_name,
                const std::filesystem::path& base_dir, Diagnostics& diagnostics,
                const SceneLimits& limits, std::optional<MeshingOptions> meshing_override,
                const std::function<void(double)>& meshing_progress = {}) {
  Scene scene;
  scene.source_file = display_name;
  scene.source_hash = fnv1a_hex(text);
  if (const auto root = parse_json_text(text, display_name, diagnostics)) {
    detail::SceneReader reader(display_name, base_dir, diagnostics, limits, meshing_override);
    reader.set_meshing_progress(meshing_progress);
    reader.read(*root, scene);
  }
  if (diagnostics.has_errors()) throw InputError(diagnostics);
  for (const Diagnostic& d : diagnostics.all())
    if (d.severity == Diagnostic::Severity::Warning)
      scene.warnings.push_back(d.format().substr(std::string("Warning: ").size()));
  return scene;
}

Scene load_file(const std::filesystem::path& file, Diagnostics& diagnostics,
                std::optional<MeshingOptions> meshing_override, const SceneLimits& limits = {},
                const std::function<void(double)>& meshing_progress = {}) {
  const std::string name = file.string();
  const auto text = read_input_file(file, name, max_json_file_bytes, "scene file", diagnostics);
  if (!text) throw InputError(diagnostics);
  return load_text(*text, name, file.parent_path(), diagnostics, limits, meshing_override,
                   meshing_progress);
}

}  // namespace

Scene load_scene_text(std::string_view text, const std::string& display_name,
                      const std::filesystem::path& base_dir, Diagnostics& diagnostics,
                      const SceneLimits& limits) {
  return load_text(text, display_name, base_dir, diagnostics, limits, std::nullopt);
}

Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics) {
  return load_file(file, diagnostics, std::nullopt);
}

Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics,
                 const SceneLimits& limits, const std::function<void(double)>& meshing_progress) {
  return load_file(file, diagnostics, std::nullopt, limits, meshing_progress);
}

Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics,
                 const MeshingOptions& meshing) {
  return load_file(file, diagnostics, meshing);
}

Scene load_scene(const std::filesystem::path& file, Diagnostics& diagnostics,
                 const std::function<void(double)>& meshing_progress) {
  return load_file(file, diagnostics, std::nullopt, {}, meshing_progress);
}

}  // namespace relrad
