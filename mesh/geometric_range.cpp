#include "mesh/geometric_range.hpp"

#include <cmath>
#include <cstdio>

#include "mesh/patch_mesh.hpp"

namespace relrad {

namespace {

std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// The first problem of one face (empty if none): area, normal, edges against min_edge_m.
std::string face_problem(const PatchMesh& mesh, int face, double min_edge_m) {
  const double area = mesh.area(face);
  if (!std::isfinite(area) || !(area > 0.0))
    return "patch " + std::to_string(face) + " has area " + number(area) + " m^2";
  const Eigen::Vector3d& n = mesh.normal(face);
  if (!finite(n) || std::abs(n.norm() - 1.0) > 1e-6)
    return "patch " + std::to_string(face) + " has no finite unit normal";
  const auto t = mesh.triangle(face);
  for (int k = 0; k < 3; ++k) {
    const double edge = (mesh.point(t[(k + 1) % 3]) - mesh.point(t[k])).norm();
    if (!(edge >= min_edge_m))
      return "patch " + std::to_string(face) + " has an edge of " + number(edge) +
             " m, below " + number(GeometricRange::min_edge_fraction) +
             " of the scene's scale (" + number(min_edge_m) + " m; single-precision ray "
             "tracing cannot resolve it)";
  }
  return {};
}

}  // namespace

std::string GeometricRange::describe() {
  return "coordinates within +-" + number(max_coordinate_m) + " m, a scene at least " +
         number(min_extent_m) + " m across, edges at least " + number(min_edge_fraction) +
         " of the scene's size";
}

std::string point_range_problem(const Eigen::Vector3d& p) {
  static const char* axis[] = {"x", "y", "z"};
  if (!p.allFinite())
    return "the point (" + number(p[0]) + ", " + number(p[1]) + ", " + number(p[2]) +
           ") m is not finite";
  for (int k = 0; k < 3; ++k) {
    if (std::abs(p[k]) > GeometricRange::max_coordinate_m)
      return std::string(axis[k]) + " = " + number(p[k]) + " m is beyond the +-" +
             number(GeometricRange::max_coordinate_m) +
             " m relrad serves (rays are traced in single precision)";
  }
  return {};
}

double range_scale_m(const Eigen::AlignedBox3d& bounds) {
  if (bounds.isEmpty()) return 0.0;
  const double largest = bounds.min().cwiseAbs().cwiseMax(bounds.max().cwiseAbs()).maxCoeff();
  return std::max(bounds.diagonal().stableNorm(), largest);
}

Eigen::AlignedBox3d mesh_bounds(const TriMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (TriMesh::VertexHandle v : mesh.vertices()) {
    const TriMesh::Point& p = mesh.point(v);
    box.extend(Eigen::Vector3d(p[0], p[1], p[2]));
  }
  return box;
}

std::string surface_range_problem(const Eigen::AlignedBox3d& bounds, double scene_scale_m) {
  if (bounds.isEmpty()) return {};
  for (const Eigen::Vector3d& corner : {bounds.min(), bounds.max()})
    if (std::string p = point_range_problem(corner); !p.empty()) return p;
  const double extent = bounds.diagonal().stableNorm();
  const double least = GeometricRange::min_edge_fraction * scene_scale_m;
  if (!(extent >= least))
    return "it is " + number(extent) + " m across, below " +
           number(GeometricRange::min_edge_fraction) + " of the scene's scale (" +
           number(scene_scale_m) + " m): single-precision ray tracing cannot resolve it";
  return {};
}

std::string scene_range_problem(const Eigen::AlignedBox3d& bounds) {
  if (bounds.isEmpty()) return {};
  for (const Eigen::Vector3d& corner : {bounds.min(), bounds.max()})
    if (std::string p = point_range_problem(corner); !p.empty()) return p;
  const double extent = bounds.diagonal().stableNorm();
  if (!(extent >= GeometricRange::min_extent_m))
    return "the scene is " + number(extent) + " m across, below the " +
           number(GeometricRange::min_extent_m) + " m relrad serves";
  return {};
}

std::vector<MeshRangeProblem> patch_mesh_range_problems(const PatchMesh& mesh) {
  std::vector<MeshRangeProblem> problems;
  Eigen::AlignedBox3d bounds;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Eigen::Vector3d p = mesh.point(v);
    if (std::string why = point_range_problem(p); !why.empty()) {
      problems.push_back({-1, "vertex " + std::to_string(v) + ": " + why});
      return problems;
    }
    bounds.extend(p);
  }
  if (std::string why = scene_range_problem(bounds); !why.empty()) {
    problems.push_back({-1, why});
    return problems;
  }
  const double min_edge = GeometricRange::min_edge_fraction * range_scale_m(bounds);
  std::vector<bool> reported(mesh.surface_names().size(), false);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const int s = mesh.surface(f);
    if (reported[s]) continue;
    if (std::string why = face_problem(mesh, f, min_edge); !why.empty()) {
      problems.push_back({s, why});
      reported[s] = true;
    }
  }
  if (!std::isfinite(mesh.total_area()))
    problems.push_back({-1, "the total area is " + number(mesh.total_area()) + " m^2"});
  return problems;
}

}  // namespace relrad
