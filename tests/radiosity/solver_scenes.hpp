// Scenes for the solver tests, built directly from primitives (no io).
#pragma once

#include <numbers>
#include <vector>

#include "mesh/patch_mesh.hpp"
#include "mesh/primitives.hpp"
#include "radiosity/scene.hpp"
#include "radiosity/solver.hpp"

namespace relrad::test {

/// Diffuse material of reflectance rho and, when exitance > 0, a uniform emitted exitance in
/// W m^-2 nm^-1 (radiance exitance / pi).
inline Material material(double rho, double exitance = 0.0) {
  Material m;
  m.reflectance = Spectrum::uniform(rho);
  if (exitance > 0.0) m.emission = Spectrum::uniform(exitance / std::numbers::pi);
  return m;
}

inline Surface surface(TriMesh mesh, int material, double edge_m, const char* name = "s") {
  Surface s;
  s.name = name;
  s.mesh = std::move(mesh);
  s.material = material;
  s.target_edge_m = edge_m;
  return s;
}

inline Scene make_scene(std::vector<Surface> surfaces, std::vector<Material> materials,
                        int bins = 4) {
  Scene scene;
  scene.materials = std::move(materials);
  scene.mesh = build_patch_mesh(std::move(surfaces), scene.meshing);
  scene.grid = WavelengthGrid(400.0, 700.0, bins);
  return scene;
}

/// Area-weighted mean of a per-face value over the faces of one surface.
inline double mean_over(const PatchMesh& m, const std::vector<double>& per_face, int surface) {
  double sum = 0.0, area = 0.0;
  for (int f = 0; f < m.face_count(); ++f)
    if (m.surface(f) == surface) {
      sum += m.area(f) * per_face[f];
      area += m.area(f);
    }
  return sum / area;
}

/// Sum over bins of a patches x bins matrix row weighted by bin width: W m^-2.
inline double band_total(const Scene& scene, const Eigen::MatrixXf& m, int row) {
  double s = 0.0;
  for (int b = 0; b < scene.grid.bins(); ++b) s += m(row, b) * scene.grid.width_nm(b);
  return s;
}

/// Emitted exitance of the first face of one surface, W m^-2 nm^-1 summed over bins (W m^-2):
/// a lamp's, which emits alike over its faces.
inline double surface_exitance(const Solution& s, int surface_index) {
  for (int f = 0; f < s.scene.mesh.face_count(); ++f)
    if (s.scene.mesh.surface(f) == surface_index) return band_total(s.scene, s.emitted, f);
  return 0.0;
}

/// Area-weighted mean of (reflected + emitted) over the patches of one surface, W m^-2 nm^-1
/// summed over bins (W m^-2).
inline double surface_mean_radiosity(const Solution& s, int surface_index) {
  double num = 0.0, den = 0.0;
  for (int f = 0; f < s.scene.mesh.face_count(); ++f) {
    if (s.scene.mesh.surface(f) != surface_index) continue;
    const double a = s.scene.mesh.area(f);
    num += a * (band_total(s.scene, s.reflected, f) + band_total(s.scene, s.emitted, f));
    den += a;
  }
  return num / den;
}

/// A closed unit room (reflectance 0.7, edge room_m) with a lamp (exitance 20, under the
/// ceiling, edge lamp_m), an occluding block (edge block_m) and, with second_block, a lower
/// block (edge lamp_m). Lengths in m; bins 4.
inline Scene closed_lamp_box(double room_m, double lamp_m, double block_m, bool second_block = false) {
  using V = Eigen::Vector3d;
  std::vector<Surface> s;
  s.push_back(surface(make_box(V(0, 0, 0), V(1, 1, 1), true), 0, room_m, "room"));
  s.push_back(surface(make_rectangle(V(0.4, 0.99, 0.4), V(0.2, 0, 0), V(0, 0, 0.2)), 1, lamp_m,
                      "lamp"));
  s.push_back(surface(make_box(V(0.55, 0.0, 0.3), V(0.8, 0.5, 0.55), false), 0, block_m, "block"));
  if (second_block)
    s.push_back(surface(make_box(V(0.1, 0.0, 0.6), V(0.3, 0.3, 0.8), false), 0, lamp_m, "block2"));
  return make_scene(std::move(s), {material(0.7), material(0.0, 20.0)}, 4);
}

/// A Cornell-like box of unit size, open at z = 0, with a ceiling light and one block.
/// Surfaces: 0 floor, 1 ceiling, 2 back, 3 left (red), 4 right (green), 5 light, 6 block.
inline Scene cornell_scene(double edge_m, int bins = 8) {
  using V = Eigen::Vector3d;
  std::vector<Material> mats{material(0.7), material(0.0), material(0.0), material(0.0, 20.0)};
  {
    std::vector<double> nm{400, 550, 560, 700};
    mats[1].reflectance = Spectrum::tabulated(nm, {0.05, 0.05, 0.6, 0.6}, Extension::Clamp);
    mats[2].reflectance = Spectrum::tabulated(nm, {0.6, 0.6, 0.1, 0.1}, Extension::Clamp);
  }
  mats[3].reflectance = Spectrum::uniform(0.78);
  std::vector<Surface> s;
  s.push_back(surface(make_rectangle(V(0, 0, 0), V(0, 0, 1), V(1, 0, 0)), 0, edge_m, "floor"));
  s.push_back(surface(make_rectangle(V(0, 1, 0), V(1, 0, 0), V(0, 0, 1)), 0, edge_m, "ceiling"));
  s.push_back(surface(make_rectangle(V(0, 0, 1), V(0, 1, 0), V(1, 0, 0)), 0, edge_m, "back"));
  s.push_back(surface(make_rectangle(V(1, 0, 0), V(0, 0, 1), V(0, 1, 0)), 1, edge_m, "left"));
  s.push_back(surface(make_rectangle(V(0, 0, 0), V(0, 1, 0), V(0, 0, 1)), 2, edge_m, "right"));
  s.push_back(surface(make_rectangle(V(0.4, 0.99, 0.4), V(0.2, 0, 0), V(0, 0, 0.2)), 3,
                      edge_m / 2, "light"));
  s.push_back(surface(make_box(V(0.55, 0.0, 0.3), V(0.8, 0.5, 0.55), false), 0, edge_m, "block"));
  return make_scene(std::move(s), std::move(mats), bins);
}

}  // namespace relrad::test
