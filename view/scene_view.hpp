// What a view needs of a solution, laid out for shading: the ray engine, per-vertex reflected
// radiance and the exact emission of every face.
#pragma once

#include <memory>
#include <vector>

#include "mesh/ray_engine.hpp"
#include "radiosity/solution.hpp"

namespace relrad {

/// A read-only shading view of a Solution (which must outlive it). Thread-safe.
class SceneView {
 public:
  explicit SceneView(const Solution& solution);

  const Solution& solution() const { return m_solution; }
  const PatchMesh& mesh() const { return m_solution.scene.mesh; }
  const WavelengthGrid& grid() const { return m_solution.scene.grid; }
  const RayEngine& engine() const { return *m_engine; }
  int bins() const { return grid().bins(); }

  /// Reflected radiance at a vertex, bins floats, W m^-2 sr^-1 nm^-1 (radiosity / pi).
  const float* vertex_radiance(int vertex) const {
    return &m_vertex_radiance[static_cast<size_t>(vertex) * bins()];
  }
  /// Total reflected radiance at a vertex over the grid, W m^-2 sr^-1.
  float vertex_total(int vertex) const { return m_vertex_total[vertex]; }
  /// Reflected radiance at barycentric (u, v) of a face (u, v as in Hit), into out (bins).
  void reflected_radiance(int face, float u, float v, float* out) const;
  float reflected_total(int face, float u, float v) const;
  /// Exact emitted radiance of a face's material, or null.
  const Spectrum* emission(int face) const;

 private:
  const Solution& m_solution;
  std::unique_ptr<RayEngine> m_engine;
  std::vector<float> m_vertex_radiance;  // vertices x bins, row-major
  std::vector<float> m_vertex_total;
};

}  // namespace relrad
