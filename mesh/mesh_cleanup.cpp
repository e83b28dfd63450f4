#include "mesh/mesh_cleanup.hpp"
#include "mesh/geometric_range.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <set>
#include <unordered_map>

#include <Eigen/Geometry>
#include <vector>

namespace relrad {

namespace {

/// Welds points closer than tolerance by hashing them into cells of that size and searching
/// the 27 neighbouring cells, so pairs straddling a cell boundary are found too.
class PointWelder {
 public:
  explicit PointWelder(double tolerance) : m_tolerance(tolerance) {}

  /// Index of the welded point equal to p within the tolerance (a new one if none).
  int insert(const Eigen::Vector3d& p) {
    const std::array<long long, 3> cell = cell_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = m_cells.find(key({cell[0] + dx, cell[1] + dy, cell[2] + dz}));
          if (it == m_cells.end()) continue;
          for (int i : it->second)
            if ((m_points[i] - p).norm() <= m_tolerance) return i;
        }
    m_points.push_back(p);
    const int index = static_cast<int>(m_points.size()) - 1;
    m_cells[key(cell)].push_back(index);
    return index;
  }
  const std::vector<Eigen::Vector3d>& points() const { return m_points; }

 private:
  std::array<long long, 3> cell_of(const Eigen::Vector3d& p) const {
    return {std::llround(p.x() / m_tolerance), std::llround(p.y() / m_tolerance),
            std::llround(p.z() / m_tolerance)};
  }
  static std::size_t key(const std::array<long long, 3>& c) {
    return static_cast<std::size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
  }
  double m_tolerance;
  std::vector<Eigen::Vector3d> m_points;
  std::unordered_map<std::size_t, std::vector<int>> m_cells;
};

Eigen::Vector3d to_eigen(const TriMesh::Point& p) { return {p[0], p[1], p[2]}; }

double bounding_diagonal(const TriMesh& mesh) {
  const Eigen::AlignedBox3d box = mesh_bounds(mesh);
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

Eigen::Vector3d area_vector(const std::array<Eigen::Vector3d, 3>& p) {
  return 0.5 * (p[1] - p[0]).cross(p[2] - p[0]);
}

}  // namespace

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

Eigen::Vector3d vertex_point(const TriMesh& mesh, TriMesh::VertexHandle v) {
  return to_eigen(mesh.point(v));
}

std::array<Eigen::Vector3d, 3> face_points(const TriMesh& mesh, TriMesh::FaceHandle f) {
  auto fv = mesh.cfv_iter(f);
  const Eigen::Vector3d a = to_eigen(mesh.point(*fv++));
  const Eigen::Vector3d b = to_eigen(mesh.point(*fv++));
  return {a, b, to_eigen(mesh.point(*fv))};
}

double mesh_area(const TriMesh& mesh) {
  double area = 0.0;
  for (TriMesh::FaceHandle f : mesh.faces()) area += area_vector(face_points(mesh, f)).norm();
  return area;
}

TriMesh clean_surface(const TriMesh& input, const std::string& surface_name,
                      MeshingReport& report) {
  const double diagonal = bounding_diagonal(input);
  PointWelder welder(std::max(1e-9 * diagonal, 1e-300));
  std::vector<int> welded(input.n_vertices());
  for (TriMesh::VertexHandle v : input.vertices())
    welded[v.idx()] = welder.insert(to_eigen(input.point(v)));

  int degenerate = 0, duplicate = 0, unshared = 0;
  std::set<std::array<int, 3>> seen;
  TriMesh mesh;
  for (const Eigen::Vector3d& p : welder.points()) mesh.add_vertex({p.x(), p.y(), p.z()});
  for (TriMesh::FaceHandle f : input.faces()) {
    std::array<int, 3> ids;
    int k = 0;
    for (TriMesh::VertexHandle v : input.fv_range(f)) ids[k++] = welded[v.idx()];
    const std::array<Eigen::Vector3d, 3> p = {welder.points()[ids[0]], welder.points()[ids[1]],
                                              welder.points()[ids[2]]};
    if (area_vector(p).norm() < 1e-12 * diagonal * diagonal) {
      ++degenerate;
      continue;
    }
    std::array<int, 3> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (!seen.insert(sorted).second) {
      ++duplicate;
      continue;
    }
    const TriMesh::VertexHandle a(ids[0]), b(ids[1]), c(ids[2]);
    if (!mesh.add_face(a, b, c).is_valid()) {
      // Non-manifold or inconsistently wound here: keep the face (and its area) on its own.
      ++unshared;
      // Copies: add_vertex may reallocate the storage mesh.point() refers to.
      const TriMesh::Point pa = mesh.point(a), pb = mesh.point(b), pc = mesh.point(c);
      mesh.add_face(mesh.add_vertex(pa), mesh.add_vertex(pb), mesh.add_vertex(pc));
    }
  }
  report.degenerate_removed += degenerate;
  report.duplicates_removed += duplicate;
  if (degenerate > 0)
    report.warnings.push_back("surface '" + surface_name + "': removed " +
                              std::to_string(degenerate) + " degenerate face(s)");
  if (duplicate > 0)
    report.warnings.push_back("surface '" + surface_name + "': removed " +
                              std::to_string(duplicate) + " duplicate face(s)");
  if (unshared > 0)
    report.warnings.push_back("surface '" + surface_name + "': " + std::to_string(unshared) +
                              " non-manifold or inconsistently wound face(s) kept unconnected");
  // Welding leaves unused points behind when faces were dropped; collect them.
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_halfedge_status();
  mesh.request_face_status();
  mesh.delete_isolated_vertices();
  mesh.garbage_collection();
  return mesh;
}

TriMesh split_sharp_vertices(const TriMesh& mesh, double sharp_angle_deg) {
  const double cos_sharp = std::cos(sharp_angle_deg * std::numbers::pi / 180.0);
  return split_vertices_along(mesh, [&](TriMesh::EdgeHandle e) {
    const TriMesh::HalfedgeHandle h = mesh.halfedge_handle(e, 0);
    const Eigen::Vector3d n0 = area_vector(face_points(mesh, mesh.face_handle(h))).normalized();
    const Eigen::Vector3d n1 = area_vector(face_points(mesh, mesh.opposite_face_handle(h))).normalized();
    return n0.dot(n1) < cos_sharp;
  });
}

TriMesh split_vertices_along(const TriMesh& mesh,
                             const std::function<bool(TriMesh::EdgeHandle)>& cut) {
  // Corner 3 f + k is face f's k-th vertex; corners are merged across every edge not cut.
  const int corner_count = 3 * static_cast<int>(mesh.n_faces());
  std::vector<int> parent(corner_count);
  std::iota(parent.begin(), parent.end(), 0);
  auto corner = [&](TriMesh::FaceHandle f, TriMesh::VertexHandle v) {
    int k = 0;
    for (TriMesh::VertexHandle w : mesh.fv_range(f)) {
      if (w == v) return 3 * f.idx() + k;
      ++k;
    }
    return -1;
  };
  for (TriMesh::EdgeHandle e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const TriMesh::HalfedgeHandle h = mesh.halfedge_handle(e, 0);
    const TriMesh::FaceHandle f0 = mesh.face_handle(h);
    const TriMesh::FaceHandle f1 = mesh.opposite_face_handle(h);
    if (cut(e)) continue;
    for (TriMesh::VertexHandle v : {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)}) {
      const int r0 = find_root(parent, corner(f0, v)), r1 = find_root(parent, corner(f1, v));
      parent[std::max(r0, r1)] = std::min(r0, r1);
    }
  }
  TriMesh split;
  std::vector<TriMesh::VertexHandle> vertex_of_root(corner_count);
  for (TriMesh::FaceHandle f : mesh.faces()) {
    std::array<TriMesh::VertexHandle, 3> handles;
    int k = 0;
    for (TriMesh::VertexHandle v : mesh.fv_range(f)) {
      const int root = find_root(parent, 3 * f.idx() + k);
      if (!vertex_of_root[root].is_valid()) vertex_of_root[root] = split.add_vertex(mesh.point(v));
      handles[k++] = vertex_of_root[root];
    }
    if (!split.add_face(handles[0], handles[1], handles[2]).is_valid()) {
      // Copies: add_vertex may reallocate the storage split.point() refers to.
      const TriMesh::Point p0 = split.point(handles[0]), p1 = split.point(handles[1]),
                           p2 = split.point(handles[2]);
      split.add_face(split.add_vertex(p0), split.add_vertex(p1), split.add_vertex(p2));
    }
  }
  return split;
}

}  // namespace relrad
