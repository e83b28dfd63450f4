// The patch mesh the solver works on: every surface of the scene as one triangle mesh.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mesh/tri_mesh.hpp"

namespace relrad {

/// One input surface before meshing: its triangles (scene frame, m), its material index, and
/// the target patch edge length in m (<= 0: keep the input triangles as they are).
struct Surface {
  std::string name;
  TriMesh mesh;
  int material = 0;
  double target_edge_m = 0.0;
  /// Its material emits: the slots next to it are meshed finer (contact_mesh.hpp, grading).
  bool emits = false;
};

/// What meshing did, for `relrad check` and warnings.
struct MeshingReport {
  int degenerate_removed = 0;
  int duplicates_removed = 0;
  std::vector<std::string> warnings;
  /// Edge lengths of the final mesh, m: min, median, max, and the fraction within
  /// [0.5, 1.5] x the surface's target.
  double edge_min_m = 0, edge_median_m = 0, edge_max_m = 0, edge_within_target = 0;
  /// With MeshingOptions::patch_count: the edge length (m) finally used for the surfaces
  /// without their own target, and how many remeshing passes it took.
  double patch_count_edge_m = 0;
  int patch_count_passes = 0;
};

/// Global meshing controls. patch_count > 0: surfaces whose target_edge_m <= 0 get one common
/// edge length chosen so that the whole mesh has patch_count faces within 5% (remeshing again
/// from the input, at most 4 passes); 0 keeps such surfaces' input triangles. Edges whose
/// faces' normals differ by more than sharp_angle_deg (degrees) are creases: kept by the
/// remesher and split in the final mesh. grid: surfaces made of quadrilaterals get a structured
/// grid (grid_mesh.hpp) instead of CGAL's isotropic remeshing. contacts: planar surfaces that
/// others stand on are meshed along the contact lines (contact_mesh.hpp).
/// progress (optional) receives the fraction of the meshing work done, in [0, 1], from any
/// thread (calls may overlap): remeshing's work is counted in expected faces (area / edge^2),
/// and a patch_count search's passes after the second count as nothing (it reaches 1 at the end).
struct MeshingOptions {
  int patch_count = 0;
  double sharp_angle_deg = 30.0;
  bool grid = true;
  bool contacts = true;
  std::function<void(double)> progress = {};
};

/// All surfaces as one triangle mesh. Per face: material, surface index, area (m^2), unit normal
/// and centroid (m). Vertices are shared within a surface except along sharp edges (dihedral
/// angle above 30 degrees), where they are split so vertex values never blur across a crease.
class PatchMesh {
 public:
  PatchMesh() = default;

  int face_count() const { return static_cast<int>(m_material.size()); }
  int vertex_count() const { return static_cast<int>(m_mesh.n_vertices()); }
  const TriMesh& mesh() const { return m_mesh; }

  int material(int face) const { return m_material[face]; }
  int surface(int face) const { return m_surface[face]; }
  double area(int face) const { return m_area[face]; }
  const Eigen::Vector3d& normal(int face) const { return m_normal[face]; }
  const Eigen::Vector3d& centroid(int face) const { return m_centroid[face]; }
  std::array<int, 3> triangle(int face) const { return m_triangle[face]; }
  /// The input patch a face lies in: the face of the base mesh that meshing made, which
  /// element subdivision (mesh/refine.hpp) splits. Equal to the face index until refined.
  int patch(int face) const { return m_patch[face]; }
  /// Position (0-2) in triangle(face) of the face's newest vertex: the edge opposite it is the
  /// one newest-vertex bisection splits next. Initially the corner opposite the longest edge.
  int newest(int face) const { return m_newest[face]; }
  /// First vertex of surface s: append adds each surface's vertices as one block.
  int surface_first_vertex(int s) const { return m_surface_first_vertex[s]; }
  Eigen::Vector3d point(int vertex) const;
  double total_area() const { return m_total_area; }
  const std::vector<std::string>& surface_names() const { return m_surface_names; }

  /// Append a surface mesh (triangles, scene frame) with one material for all its faces.
  void append(const TriMesh& surface_mesh, int material, const std::string& surface_name);
  /// Replace the per-face input patches and newest-vertex positions (both face_count() long;
  /// patches in [0, face_count()), newest in 0-2), as element subdivision or a solution file
  /// records them.
  void set_patches(std::vector<int> patch);
  void set_newest(std::vector<unsigned char> newest);

 private:
  TriMesh m_mesh;
  std::vector<int> m_material, m_surface, m_patch, m_surface_first_vertex;
  std::vector<unsigned char> m_newest;
  std::vector<double> m_area;
  std::vector<Eigen::Vector3d> m_normal, m_centroid;
  std::vector<std::array<int, 3>> m_triangle;
  std::vector<std::string> m_surface_names;
  double m_total_area = 0.0;
};

/// Mesh all surfaces: remove degenerate and duplicate faces (warning each), remesh each surface
/// isotropically with CGAL to its target edge length keeping boundaries and sharp edges, split
/// vertices along sharp edges, and combine into one PatchMesh.
PatchMesh build_patch_mesh(std::vector<Surface> surfaces, MeshingReport& report,
                           const MeshingOptions& options = {});

/// Faces within this fraction of the scene's bounding-box diagonal of a plane, and not on it
/// (1 mm in a 1 m box), cover it: the meshing cuts their outline into the plane (a lamp panel
/// under a ceiling, a sheet on a board; contact_mesh.hpp), and the solver's open fractions
/// count a hemisphere closed that close (exit_rays.hpp).
inline constexpr double covering_gap_of_diagonal = 1e-3;

/// The edge length (m) that gives about patch_count near-equilateral triangles over total_area_m2.
double edge_for_patch_count(double total_area_m2, int patch_count);

}  // namespace relrad
