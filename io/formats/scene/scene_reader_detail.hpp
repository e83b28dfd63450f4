// The scene reader's internals, shared by scene_reader.cpp (the document, materials, meshing)
// and scene_shapes.cpp (shapes, transforms, mesh files).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/formats/json/json_checks.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/formats/scene/spectrum_json.hpp"
#include "mesh/primitives.hpp"

namespace relrad::detail {

// One surface waiting for its patch edge length: sphere and disk tessellation depend on it, and
// under "patch_count" it depends on the area of everything.
struct PendingSurface {
  std::string name;
  std::string pointer;  // the shape's JSON pointer, for errors
  int material = 0;
  double patch_size_m = 0.0;  // this shape's own target edge, 0 if none
  double area_m2 = 0.0;       // in the scene frame (an estimate for curved shapes)
  Transform transform = Transform::Identity();
  bool has_transform = false;  // the shape has a "transform" key (for error places)
  double input_faces = 0.0;    // mesh files: triangles read (kept when nothing remeshes them)
  std::function<TriMesh(double edge_in_shape_frame)> make;
};

struct MeshingChoice {
  double patch_size_m = 0.0;  // global target edge; 0: keep input triangles (or use patch_count)
  MeshingOptions options;
};

class SceneReader {
 public:
  SceneReader(const std::string& display_name, const std::filesystem::path& base_dir,
              Diagnostics& diagnostics, const SceneLimits& limits,
              std::optional<MeshingOptions> meshing_override = std::nullopt)
      : m_checker(display_name, diagnostics), m_spectra(m_checker, base_dir),
        m_base_dir(base_dir), m_limits(limits), m_meshing_override(meshing_override) {}

  void read(const nlohmann::json& root, Scene& scene);
  /// Receives the meshing's progress (MeshingOptions::progress), if set.
  void set_meshing_progress(std::function<void(double)> progress) {
    m_meshing_progress = std::move(progress);
  }

 private:
  void read_version(const JsonNode& root);
  WavelengthGrid read_grid(const JsonNode& root);
  MeshingChoice read_meshing(const JsonNode& root);
  SceneSolverSettings read_solver(const JsonNode& root);
  MeshingChoice apply_meshing_override(MeshingChoice file_choice);
  void read_materials(const JsonNode& root, Scene& scene);
  void read_shapes(const JsonNode& root);
  void read_shape(const JsonNode& shape);
  void read_mesh_shape(const JsonNode& shape, const PendingSurface& common);
  std::optional<PendingSurface> read_primitive(const JsonNode& shape, const std::string& type,
                                               PendingSurface common);
  Transform read_transform(const JsonNode& shape);
  bool in_range(const JsonNode& shape, const char* key,
                const std::optional<std::array<double, 3>>& value);
  bool in_range(const JsonNode& shape, const char* key, std::optional<double> size);
  bool transformed_in_range(const PendingSurface& s, const TriMesh& mesh);
  void check_mesh_range(const std::vector<Surface>& surfaces);
  void check_patch_range(const PatchMesh& mesh);
  std::optional<int> material_ref(const JsonNode& node);
  std::vector<Surface> make_surfaces(const MeshingChoice& meshing);
  double check_patch_estimate(const MeshingChoice& meshing);
  void check_emitters(const Scene& scene);
  /// After meshing: warns of surfaces facing away from all others and of emitters whose light
  /// mostly escapes (scene_light_check.cpp).
  void check_light_paths(const Scene& scene);

  JsonChecker m_checker;
  SpectrumReader m_spectra;
  std::filesystem::path m_base_dir;
  SceneLimits m_limits;
  std::optional<MeshingOptions> m_meshing_override;  // replaces the file's "meshing" if set
  std::function<void(double)> m_meshing_progress;
  std::map<std::string, int> m_material_index;
  std::vector<bool> m_material_used;
  std::vector<std::string> m_material_pointer;
  std::vector<PendingSurface> m_pending;
};

}  // namespace relrad::detail
