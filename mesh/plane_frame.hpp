// A plane's 2D frame and the 2D geometry of triangles in it, for meshing planar surfaces along
// lines (contact_mesh.cpp, slot_grading.cpp). Internal to mesh/; lengths in m.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mesh/tri_mesh.hpp"

namespace relrad {

/// Triangles in a plane's 2D coordinates (m).
using Triangles2d = std::vector<std::array<Eigen::Vector2d, 3>>;

/// A straight segment in a plane's 2D coordinates (m).
using Segment2d = std::array<Eigen::Vector2d, 2>;

/// A plane with a right-handed frame (e1 x e2 = normal), for 2D coordinates in m.
struct PlaneFrame {
  Eigen::Vector3d origin, e1, e2, normal;
  Eigen::Vector2d to_2d(const Eigen::Vector3d& p) const { return {(p - origin).dot(e1), (p - origin).dot(e2)}; }
  Eigen::Vector3d to_3d(double x, double y) const { return origin + x * e1 + y * e2; }
  double height(const Eigen::Vector3d& p) const { return (p - origin).dot(normal); }
};

/// The plane of mesh when every face normal is within 3e-5 rad of the area-weighted mean and
/// every vertex within tolerance_m of the plane.
std::optional<PlaneFrame> plane_of(const TriMesh& mesh, double tolerance_m);

/// The triangles of mesh in the plane's 2D coordinates.
Triangles2d triangles_2d(const TriMesh& mesh, const PlaneFrame& plane);

/// Distance (m) from p to the triangle's interior in 2D: 0 inside or on it.
double distance_to_triangle(const Eigen::Vector2d& p, const std::array<Eigen::Vector2d, 3>& t);

/// Distance (m) from x to the segment s in 2D.
double distance_to_segment(const Eigen::Vector2d& x, const Segment2d& s);

/// True when x lies on one of the triangles (distance 0).
bool covered_by(const Eigen::Vector2d& x, const Triangles2d& triangles);

/// The pieces of the 2D segment p + t (q - p), t in [0, 1], that lie on the triangles (within
/// tolerance_m of one), as merged parameter intervals: a contact line that runs past the
/// surface's edge (a sill reaching out of its window niche along the reveal) is kept where it
/// is on the surface.
std::vector<std::array<double, 2>> pieces_on(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                                             const Triangles2d& triangles, double tolerance_m);

}  // namespace relrad
