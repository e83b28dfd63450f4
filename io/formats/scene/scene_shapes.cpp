// Shapes of a scene: primitives, transforms and mesh files, read into surfaces that wait for
// their patch size (SceneReader, see scene_reader_detail.hpp).
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "io/formats/mesh/mesh_reader.hpp"
#include "io/guards/input_file.hpp"
#include "io/formats/scene/scene_reader_detail.hpp"
#include "mesh/geometric_range.hpp"
#include "mesh/mesh_cleanup.hpp"

namespace relrad::detail {

namespace {

using Eigen::Vector3d;

Vector3d to_vector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

// A point or size given in the file (corner, u, v, min, max, center, radius, translate),
// checked against the geometric range before anything is computed from it.
bool SceneReader::in_range(const JsonNode& shape, const char* key,
                           const std::optional<std::array<double, 3>>& value) {
  if (!value) return false;
  const std::string why = point_range_problem(to_vector(*value));
  if (why.empty()) return true;
  m_checker.error(pointer_append(shape.pointer, key), why);
  return false;
}

bool SceneReader::in_range(const JsonNode& shape, const char* key, std::optional<double> size) {
  if (!size) return false;
  if (std::abs(*size) <= GeometricRange::max_coordinate_m) return true;  // finite: read so
  m_checker.error(pointer_append(shape.pointer, key),
                  format_number(*size) + " m is beyond the +-" +
                      format_number(GeometricRange::max_coordinate_m) +
                      " m relrad serves (rays are traced in single precision)");
  return false;
}

// The shape as made and transformed (in the scene frame): every vertex in range. Reported at
// the transform when there is one (its product made the value), else at the shape.
bool SceneReader::transformed_in_range(const PendingSurface& s, const TriMesh& mesh) {
  const Eigen::AlignedBox3d box = mesh_bounds(mesh);
  if (box.isEmpty()) return true;
  std::string why = point_range_problem(box.min());
  if (why.empty()) why = point_range_problem(box.max());
  if (why.empty()) return true;
  m_checker.error(s.has_transform ? pointer_append(s.pointer, "transform") : s.pointer,
                  "the shape in the scene frame has a vertex with " + why);
  return false;
}

void SceneReader::read_shapes(const JsonNode& root) {
  const auto node = m_checker.member(root, "shapes", true);
  if (!node) return;
  if (!(*node)->is_array() || (*node)->empty()) {
    m_checker.error(node->pointer,
                    "must be a non-empty array of shapes, got " + json_type_phrase(**node));
    return;
  }
  for (std::size_t i = 0; i < (*node)->size(); ++i)
    read_shape({&(**node)[i], pointer_append(node->pointer, i)});
}

void SceneReader::read_shape(const JsonNode& shape) {
  if (!m_checker.expect_object(shape)) return;
  const auto type =
      m_checker.choice(shape, "type", true, {"mesh", "rectangle", "box", "sphere", "disk"});
  if (!type) return;
  if (*type == "mesh")
    m_checker.check_keys(shape, {"type", "name", "file", "material", "materials", "transform",
                                 "patch_size"});
  else if (*type == "rectangle")
    m_checker.check_keys(shape, {"type", "name", "corner", "u", "v", "material", "transform",
                                 "patch_size"});
  else if (*type == "box")
    m_checker.check_keys(shape, {"type", "name", "min", "max", "inward", "material", "transform",
                                 "patch_size"});
  else if (*type == "sphere")
    m_checker.check_keys(shape, {"type", "name", "center", "radius", "inward", "material",
                                 "transform", "patch_size"});
  else
    m_checker.check_keys(shape, {"type", "name", "center", "normal", "radius", "material",
                                 "transform", "patch_size"});
  PendingSurface common;
  common.name = m_checker.string(shape, "name", false).value_or(shape.pointer.substr(1));
  common.pointer = shape.pointer;
  common.patch_size_m = m_checker.number(shape, "patch_size", false, positive()).value_or(0.0);
  common.transform = read_transform(shape);
  common.has_transform = shape->contains("transform");
  if (*type == "mesh") return read_mesh_shape(shape, common);
  const auto material = m_checker.member(shape, "material", true);
  auto surface = read_primitive(shape, *type, common);
  const auto index = material ? material_ref(*material) : std::nullopt;
  if (surface && index) {
    surface->material = *index;
    m_pending.push_back(std::move(*surface));
  }
}

Transform SceneReader::read_transform(const JsonNode& shape) {
  Transform t = Transform::Identity();
  const auto node = m_checker.member(shape, "transform", false);
  if (!node || !m_checker.expect_object(*node)) return t;
  m_checker.check_keys(*node, {"scale", "rotate", "translate"});
  if (const auto translate = m_checker.vec3(*node, "translate", false);
      in_range(*node, "translate", translate))
    t.translate(to_vector(*translate));
  if (const auto rotate = m_checker.member(*node, "rotate", false);
      rotate && m_checker.expect_object(*rotate)) {
    m_checker.check_keys(*rotate, {"axis", "angle_deg"});
    const auto axis = m_checker.vec3(*rotate, "axis", true);
    const auto angle = m_checker.number(*rotate, "angle_deg", true);
    if (axis && to_vector(*axis).norm() == 0.0)
      m_checker.error(pointer_append(rotate->pointer, "axis"), "must not be the zero vector");
    else if (axis && angle)
      t.rotate(Eigen::AngleAxisd(*angle * std::numbers::pi / 180.0, to_vector(*axis).normalized()));
  }
  if (const auto scale = m_checker.member(*node, "scale", false)) {
    std::optional<std::array<double, 3>> s;
    if (!(*scale)->is_number()) {
      s = m_checker.as_vec3(*scale);
    } else if (const auto x = m_checker.as_number(*scale)) {
      s = std::array<double, 3>{*x, *x, *x};
    }
    if (s && ((*s)[0] == 0.0 || (*s)[1] == 0.0 || (*s)[2] == 0.0))
      m_checker.error(scale->pointer, "scale factors must not be 0");
    else if (s)
      t.scale(to_vector(*s));
  }
  return t;  // applied to a point: scale, then rotate, then translate
}

std::optional<PendingSurface> SceneReader::read_primitive(const JsonNode& shape,
                                                          const std::string& type,
                                                          PendingSurface s) {
  const double det = std::abs(s.transform.linear().determinant());
  const double area_factor = std::pow(det, 2.0 / 3.0);
  if (type == "rectangle") {
    const auto c = m_checker.vec3(shape, "corner", true);
    const auto u = m_checker.vec3(shape, "u", true), v = m_checker.vec3(shape, "v", true);
    // Every key checked (all errors at once), then all must pass.
    const bool corner_ok = in_range(shape, "corner", c), u_ok = in_range(shape, "u", u),
               v_ok = in_range(shape, "v", v);
    if (!(corner_ok && u_ok && v_ok)) return std::nullopt;
    const Vector3d corner = to_vector(*c), uu = to_vector(*u), vv = to_vector(*v);
    s.area_m2 = uu.cross(vv).norm() * area_factor;
    if (!(s.area_m2 > 0.0)) {
      m_checker.error(shape.pointer, "u and v must be non-zero and not parallel");
      return std::nullopt;
    }
    s.make = [=](double) { return make_rectangle(corner, uu, vv); };
  } else if (type == "box") {
    const auto lo = m_checker.vec3(shape, "min", true), hi = m_checker.vec3(shape, "max", true);
    const bool inward = m_checker.boolean(shape, "inward", false).value_or(false);
    const bool lo_ok = in_range(shape, "min", lo), hi_ok = in_range(shape, "max", hi);
    if (!(lo_ok && hi_ok)) return std::nullopt;
    const Vector3d a = to_vector(*lo), b = to_vector(*hi), d = b - a;
    if (!(d.minCoeff() > 0.0)) {
      m_checker.error(pointer_append(shape.pointer, "max"), "must exceed \"min\" in x, y and z");
      return std::nullopt;
    }
    s.area_m2 = 2.0 * (d.x() * d.y() + d.y() * d.z() + d.z() * d.x()) * area_factor;
    s.make = [=](double) { return make_box(a, b, inward); };
  } else if (type == "sphere") {
    const auto c = m_checker.vec3(shape, "center", true);
    const auto r = m_checker.number(shape, "radius", true, positive());
    const bool inward = m_checker.boolean(shape, "inward", false).value_or(false);
    const bool c_ok = in_range(shape, "center", c), r_ok = in_range(shape, "radius", r);
    if (!(c_ok && r_ok)) return std::nullopt;
    const Vector3d center = to_vector(*c);
    s.area_m2 = 4.0 * std::numbers::pi * *r * *r * area_factor;
    s.make = [=, radius = *r](double edge) { return make_sphere(center, radius, edge, inward); };
  } else {
    const auto c = m_checker.vec3(shape, "center", true);
    const auto n = m_checker.vec3(shape, "normal", true);
    const auto r = m_checker.number(shape, "radius", true, positive());
    if (n && to_vector(*n).norm() == 0.0) {
      m_checker.error(pointer_append(shape.pointer, "normal"), "must not be the zero vector");
      return std::nullopt;
    }
    const bool c_ok = in_range(shape, "center", c), r_ok = in_range(shape, "radius", r);
    if (!(c_ok && r_ok) || !n) return std::nullopt;
    const Vector3d center = to_vector(*c), normal = to_vector(*n).normalized();
    s.area_m2 = std::numbers::pi * *r * *r * area_factor;
    s.make = [=, radius = *r](double edge) { return make_disk(center, normal, radius, edge); };
  }
  return s;
}

void SceneReader::read_mesh_shape(const JsonNode& shape, const PendingSurface& common) {
  const auto file = m_checker.string(shape, "file", true);
  const auto single = m_checker.member(shape, "material", false);
  const auto mapping = m_checker.member(shape, "materials", false);
  if (single && mapping)
    m_checker.error(shape.pointer, "give either \"material\" or \"materials\", not both");
  else if (!single && !mapping)
    m_checker.error(shape.pointer, "missing key \"material\" (one for the whole file) or "
                                   "\"materials\" (per OBJ object or group, \"*\" for the rest)");
  if (mapping && !(*mapping)->is_object()) {
    m_checker.error(mapping->pointer, "must be an object mapping group names to materials, got " +
                                          json_type_phrase(**mapping));
    return;
  }
  if (!file) return;
  const std::filesystem::path path = (m_base_dir / *file).lexically_normal();
  const auto& formats = supported_mesh_extensions();
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (std::find(formats.begin(), formats.end(), ext) == formats.end()) {
    m_checker.error(pointer_append(shape.pointer, "file"),
                    "unsupported mesh format \"" + ext + "\"; use .obj, .ply, .off or .stl");
    return;
  }
  if (const std::string problem = input_file_problem(path, max_mesh_file_bytes, "mesh file");
      !problem.empty()) {
    m_checker.error(pointer_append(shape.pointer, "file"),
                    "cannot open mesh file \"" + *file + "\": " + named_file_problem(problem));
    return;
  }
  std::vector<MeshPart> parts = read_mesh_file(path, path.string(), m_checker.diagnostics());
  std::map<std::string, int> group_material;
  std::vector<std::string> groups;
  for (const MeshPart& p : parts) groups.push_back(p.name.empty() ? "*" : p.name);
  std::string group_list;
  for (const std::string& g : groups) group_list += (group_list.empty() ? "\"" : ", \"") + g + "\"";
  std::optional<int> fallback = single ? material_ref(*single) : std::nullopt;
  if (mapping) {
    for (const auto& [group, value] : (*mapping)->items()) {
      const JsonNode entry{&value, pointer_append(mapping->pointer, group)};
      const auto index = material_ref(entry);
      if (group == "*") {
        fallback = index;
      } else if (std::find(groups.begin(), groups.end(), group) == groups.end()) {
        if (!parts.empty())
          m_checker.error(entry.pointer, "no group \"" + group + "\" in \"" + *file +
                                             "\" (groups: " + group_list + ")" +
                                             did_you_mean(group, groups));
      } else if (index) {
        group_material[group] = *index;
      }
    }
  }
  std::vector<std::string> unmapped;
  for (MeshPart& part : parts) {
    const auto it = group_material.find(part.name);
    const std::optional<int> material = it != group_material.end() ? it->second : fallback;
    if (!material) {
      unmapped.push_back(part.name);
      continue;
    }
    PendingSurface s = common;
    s.name = common.name + (part.name.empty() ? "" : ":" + part.name);
    s.material = *material;
    transform_mesh(part.mesh, s.transform);
    if (!transformed_in_range(s, part.mesh)) continue;
    s.transform = Transform::Identity();
    s.area_m2 = mesh_area(part.mesh);
    s.input_faces = static_cast<double>(part.mesh.n_faces());
    s.make = [mesh = std::move(part.mesh)](double) { return mesh; };
    m_pending.push_back(std::move(s));
  }
  if (!unmapped.empty() && mapping && !(*mapping)->contains("*")) {
    std::string list;
    for (const std::string& g : unmapped) list += (list.empty() ? "\"" : ", \"") + g + "\"";
    m_checker.error(mapping->pointer, "no material for group(s) " + list + " of \"" + *file +
                                          "\"; map them or give \"*\" (groups: " + group_list +
                                          ")");
  }
}

}  // namespace relrad::detail
