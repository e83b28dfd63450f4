// Plane frames and 2D triangle geometry (see plane_frame.hpp).
#include "mesh/plane_frame.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "mesh/mesh_cleanup.hpp"

namespace relrad {

namespace {

/// The z of u x v (2D).
double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

}  // namespace

std::optional<PlaneFrame> plane_of(const TriMesh& mesh, double tolerance_m) {
  if (mesh.n_faces() == 0) return std::nullopt;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> normals;
  for (TriMesh::FaceHandle f : mesh.faces()) {
    const auto [a, b, c] = face_points(mesh, f);
    normals.push_back((b - a).cross(c - a));
    sum += normals.back();
  }
  PlaneFrame plane;
  plane.normal = sum.normalized();
  for (const Eigen::Vector3d& n : normals)
    if (!(n.normalized().dot(plane.normal) > 1.0 - 4.5e-10)) return std::nullopt;
  plane.origin = vertex_point(mesh, *mesh.vertices_begin());
  for (TriMesh::VertexHandle v : mesh.vertices())
    if (!(std::abs(plane.height(vertex_point(mesh, v))) <= tolerance_m)) return std::nullopt;
  const Eigen::Vector3d& n = plane.normal;
  const Eigen::Vector3d axis = std::abs(n.x()) < 0.6 ? Eigen::Vector3d::UnitX()
                               : std::abs(n.y()) < 0.6 ? Eigen::Vector3d::UnitY()
                                                       : Eigen::Vector3d::UnitZ();
  plane.e1 = n.cross(axis).normalized();
  plane.e2 = n.cross(plane.e1);
  return plane;
}

Triangles2d triangles_2d(const TriMesh& mesh, const PlaneFrame& plane) {
  Triangles2d out;
  for (TriMesh::FaceHandle f : mesh.faces()) {
    std::array<Eigen::Vector2d, 3> t;
    int k = 0;
    for (TriMesh::VertexHandle v : mesh.fv_range(f)) t[k++] = plane.to_2d(vertex_point(mesh, v));
    out.push_back(t);
  }
  return out;
}

double distance_to_triangle(const Eigen::Vector2d& p, const std::array<Eigen::Vector2d, 3>& t) {
  const double orientation = cross(t[1] - t[0], t[2] - t[0]);
  double worst = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d a = t[k], b = t[(k + 1) % 3];
    const double length = (b - a).norm();
    if (length == 0.0) continue;
    // Signed distance outside edge a->b (positive outside for either orientation).
    const double outside = -cross(b - a, p - a) / length * (orientation >= 0 ? 1.0 : -1.0);
    worst = std::max(worst, outside);
  }
  return worst;
}

std::vector<std::array<double, 2>> pieces_on(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                                             const Triangles2d& triangles, double tolerance_m) {
  std::vector<std::array<double, 2>> spans;
  for (const auto& t : triangles) {
    const double orientation = cross(t[1] - t[0], t[2] - t[0]) >= 0 ? 1.0 : -1.0;
    double lo = 0.0, hi = 1.0;
    for (int k = 0; k < 3 && lo <= hi; ++k) {
      const Eigen::Vector2d a = t[k], b = t[(k + 1) % 3];
      const double length = (b - a).norm();
      if (length == 0.0) continue;
      // Signed distance outside edge a->b, linear along the segment: d0 + s (d1 - d0). An end
      // within tolerance_m counts as on the edge; an end beyond it is cut at the edge itself,
      // so that no piece ends outside the surface.
      const double d0 = -cross(b - a, p - a) / length * orientation;
      const double d1 = -cross(b - a, q - a) / length * orientation;
      if (d0 > tolerance_m && d1 > tolerance_m) hi = -1.0;
      else if (d0 > tolerance_m) lo = std::max(lo, d1 < 0 ? d0 / (d0 - d1) : 1.0);
      else if (d1 > tolerance_m) hi = std::min(hi, d0 < 0 ? d0 / (d0 - d1) : 0.0);
    }
    if (lo <= hi) spans.push_back({lo, hi});
  }
  std::sort(spans.begin(), spans.end());
  const double length = (q - p).norm(), join = length > 0 ? tolerance_m / length : 1.0;
  std::vector<std::array<double, 2>> merged;
  for (const auto& span : spans)
    if (!merged.empty() && span[0] <= merged.back()[1] + join) merged.back()[1] = std::max(merged.back()[1], span[1]);
    else merged.push_back(span);
  std::erase_if(merged, [&](const auto& m) { return (m[1] - m[0]) * length <= tolerance_m; });
  return merged;
}

double distance_to_segment(const Eigen::Vector2d& x, const Segment2d& s) {
  const Eigen::Vector2d d = s[1] - s[0];
  const double t = d.squaredNorm() > 0 ? std::clamp((x - s[0]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - s[0] - t * d).norm();
}

bool covered_by(const Eigen::Vector2d& x, const Triangles2d& triangles) {
  return std::any_of(triangles.begin(), triangles.end(), [&](const auto& t) { return distance_to_triangle(x, t) == 0.0; });
}

}  // namespace relrad
