// The geometric range relrad serves: the one definition every check of a coordinate, size,
// transform result, observer position or worldline point uses (io/ with the file and place,
// mesh/ and view/ as a last guard before OpenMesh, CGAL and Embree see a value).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mesh/tri_mesh.hpp"

namespace relrad {

class PatchMesh;

/// Limits of the geometry relrad computes with (lengths in m).
///
/// Embree intersects in single precision (float: largest value 3.4e38, relative spacing
/// 1.19e-7, denormals flushed to zero). Its ray-triangle test multiplies three coordinate
/// differences (the plane distance dot(v0 - origin, cross(e1, e2))), so coordinates within
/// +-max_coordinate_m keep those products below (2e12 m)^3 = 8e36, 40x under float's largest;
/// 1e12 m is 6.7 AU, light travels it in 56 minutes.
/// min_extent_m: a scene (all its shapes' bounding box) at least 1 um across, the geometric
/// optics limit of visible light and far above where products of its lengths underflow.
/// min_edge_fraction: every patch edge (and every surface's extent) at least 1e-6 of the
/// scene's scale (the larger of its bounding-box diagonal and its largest |coordinate|), i.e.
/// 8 float spacings at the scene's largest coordinate, so no patch collapses in float.
struct GeometricRange {
  static constexpr double max_coordinate_m = 1e12;
  static constexpr double min_extent_m = 1e-6;
  static constexpr double min_edge_fraction = 1e-6;

  /// "|coordinates| <= 1e12 m" and similar phrases for error messages.
  static std::string describe();
};

/// Empty when every component of p is finite and within +-max_coordinate_m, else why not
/// ("x = 1e+308 m is beyond the +-1e12 m relrad serves ...").
std::string point_range_problem(const Eigen::Vector3d& p);

/// The scale (m) edges are compared with: the larger of the bounding-box diagonal and the
/// largest |coordinate| of the box (float spacing grows with the coordinates' magnitude).
double range_scale_m(const Eigen::AlignedBox3d& bounds);

/// Bounding box of a triangle mesh's vertices, m (empty box for an empty mesh).
Eigen::AlignedBox3d mesh_bounds(const TriMesh& mesh);

/// Empty when a surface with these bounds fits the range in a scene of scale scene_scale_m:
/// every point in range, extent (diagonal) at least min_edge_fraction x scene_scale_m.
std::string surface_range_problem(const Eigen::AlignedBox3d& bounds, double scene_scale_m);

/// Empty when a scene with these bounds (all shapes) is in range: points in range, diagonal at
/// least min_extent_m.
std::string scene_range_problem(const Eigen::AlignedBox3d& bounds);

/// One problem of a patch mesh, on surface index `surface` (-1: the whole mesh).
struct MeshRangeProblem {
  int surface = -1;
  std::string message;
};

/// Everything a ray engine and a solve rely on: every vertex in range, the scene's extent at
/// least min_extent_m, every face's area finite and positive, its normal finite and of unit
/// length, every edge at least min_edge_fraction x the scene's scale, the total area finite.
/// NaN or Inf computed anywhere is a problem. At most one problem per surface (its first).
std::vector<MeshRangeProblem> patch_mesh_range_problems(const PatchMesh& mesh);

}  // namespace relrad
