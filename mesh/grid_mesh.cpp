// Structured meshing of quadrilateral surfaces (see grid_mesh.hpp).
#include "mesh/grid_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "mesh/mesh_cleanup.hpp"

namespace relrad {

namespace {

using VertexHandle = TriMesh::VertexHandle;

/// A quadrilateral of two input triangles, corners counter-clockwise about the faces' normal;
/// side k runs from corner k to corner k + 1 and belongs to chord class side_class[k].
struct Quad {
  std::array<VertexHandle, 4> corner;
  std::array<int, 4> side_class{};
};

/// The quadrilaterals of a surface and the chord classes of their sides: opposite sides of a
/// quad and shared sides are one class, with one division count, so the grid is conforming.
struct QuadLayout {
  std::vector<Quad> quads;
  std::vector<double> class_length_m;  // longest side of each class
};

/// Corners (a, d, b, c) of the quad made by face f = (a, b, c) and the face g = (b, a, d) across
/// f's halfedge a->b, when the two are nearly coplanar (normals within 1 degree), the quad is
/// convex and no corner angle is below asin(0.3) = 17 degrees (no sliver cells). A quad that is
/// not quite planar (the official Cornell box's red wall is 3.2 mm out of plane over 0.55 m)
/// keeps its two triangles: grid points are placed on them.
std::optional<std::array<VertexHandle, 4>> quad_across(const TriMesh& mesh,
                                                       TriMesh::HalfedgeHandle h) {
  const TriMesh::HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
  if (mesh.is_boundary(h) || mesh.is_boundary(o)) return std::nullopt;
  const VertexHandle a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
  const VertexHandle c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
  const VertexHandle d = mesh.to_vertex_handle(mesh.next_halfedge_handle(o));
  const std::array<VertexHandle, 4> q{a, d, b, c};
  const Eigen::Vector3d n = (vertex_point(mesh, b) - vertex_point(mesh, a)).cross(vertex_point(mesh, c) - vertex_point(mesh, a)).normalized();
  const Eigen::Vector3d m = (vertex_point(mesh, a) - vertex_point(mesh, b)).cross(vertex_point(mesh, d) - vertex_point(mesh, b)).normalized();
  if (!(n.dot(m) >= std::cos(std::numbers::pi / 180.0))) return std::nullopt;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = vertex_point(mesh, q[k]);
    const Eigen::Vector3d to_next = vertex_point(mesh, q[(k + 1) % 4]) - p;
    const Eigen::Vector3d to_prev = vertex_point(mesh, q[(k + 3) % 4]) - p;
    // Convex with counter-clockwise corners: every corner turns left about n (for a bent
    // quad, about f's normal, which is within 1 degree of g's).
    if (!(to_next.cross(to_prev).dot(n) >= 0.3 * to_next.norm() * to_prev.norm()))
      return std::nullopt;
  }
  return q;
}

/// Pair every face with a neighbour into a quad (the longest shared edge first), then join
/// the sides into chord classes; nullopt when some face finds no partner or a class holds
/// sides whose lengths differ by more than 2x (cells would be far from square).
std::optional<QuadLayout> quad_layout(const TriMesh& mesh) {
  std::vector<char> used(mesh.n_faces(), 0);
  QuadLayout layout;
  for (TriMesh::FaceHandle f : mesh.faces()) {
    if (used[f.idx()]) continue;
    std::vector<TriMesh::HalfedgeHandle> sides;
    for (TriMesh::HalfedgeHandle h : mesh.fh_range(f)) sides.push_back(h);
    auto length = [&](TriMesh::HalfedgeHandle h) {
      return (vertex_point(mesh, mesh.to_vertex_handle(h)) - vertex_point(mesh, mesh.from_vertex_handle(h))).norm();
    };
    std::stable_sort(sides.begin(), sides.end(),
                     [&](auto x, auto y) { return length(x) > length(y); });
    bool paired = false;
    for (TriMesh::HalfedgeHandle h : sides) {
      const TriMesh::FaceHandle g = mesh.opposite_face_handle(h);
      if (!g.is_valid() || used[g.idx()]) continue;
      if (const auto corners = quad_across(mesh, h)) {
        used[f.idx()] = used[g.idx()] = 1;
        layout.quads.push_back({*corners, {}});
        paired = true;
        break;
      }
    }
    if (!paired) return std::nullopt;
  }
  // Sides are keyed by their (smaller, larger) vertex index; opposite sides are unioned.
  std::map<std::pair<int, int>, int> side_index;
  std::vector<double> side_length;
  auto side_of = [&](VertexHandle u, VertexHandle v) {
    const std::pair<int, int> key = std::minmax(u.idx(), v.idx());  // a copy: minmax returns references
    const auto [it, added] = side_index.emplace(key, static_cast<int>(side_length.size()));
    if (added) side_length.push_back((vertex_point(mesh, u) - vertex_point(mesh, v)).norm());
    return it->second;
  };
  std::vector<std::array<int, 4>> quad_sides;
  for (const Quad& q : layout.quads) {
    std::array<int, 4> s{};
    for (int k = 0; k < 4; ++k) s[k] = side_of(q.corner[k], q.corner[(k + 1) % 4]);
    quad_sides.push_back(s);
  }
  std::vector<int> parent(side_length.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& s : quad_sides)
    for (int k : {0, 1}) parent[find_root(parent, s[k])] = find_root(parent, s[k + 2]);
  std::vector<int> class_of_root(side_length.size(), -1);
  std::vector<double> shortest;
  for (std::size_t i = 0; i < side_length.size(); ++i) {
    int& c = class_of_root[find_root(parent, static_cast<int>(i))];
    if (c < 0) {
      c = static_cast<int>(layout.class_length_m.size());
      layout.class_length_m.push_back(0.0);
      shortest.push_back(side_length[i]);
    }
    layout.class_length_m[c] = std::max(layout.class_length_m[c], side_length[i]);
    shortest[c] = std::min(shortest[c], side_length[i]);
  }
  for (std::size_t c = 0; c < shortest.size(); ++c)
    if (!(layout.class_length_m[c] <= 2.0 * shortest[c])) return std::nullopt;
  for (std::size_t i = 0; i < layout.quads.size(); ++i)
    for (int k = 0; k < 4; ++k)
      layout.quads[i].side_class[k] = class_of_root[find_root(parent, quad_sides[i][k])];
  return layout;
}

/// Divisions of each chord class at target_edge_m: max(1, round(length / target)), capped at
/// 2^20 so that counts stay finite for any target (the face cap then refuses the grid).
std::vector<long> class_divisions(const QuadLayout& layout, double target_edge_m) {
  std::vector<long> n(layout.class_length_m.size());
  for (std::size_t c = 0; c < n.size(); ++c)
    n[c] = std::clamp(std::lround(std::min(layout.class_length_m[c] / target_edge_m, 1048576.0)),
                      1L, 1048576L);
  return n;
}

/// Faces of the grid, summed in double so that no layout overflows; at most 2^62.
long face_count(const QuadLayout& layout, const std::vector<long>& n) {
  double faces = 0;
  for (const Quad& q : layout.quads)
    faces += 2.0 * static_cast<double>(n[q.side_class[0]]) * static_cast<double>(n[q.side_class[1]]);
  return static_cast<long>(std::min(faces, 0x1p62));
}

/// The grid of one layout: side division points are made once per side (from its lower-index
/// vertex), interior points on the quad's two input triangles.
std::optional<TriMesh> build_grid(const TriMesh& mesh, const QuadLayout& layout,
                                  const std::vector<long>& n) {
  TriMesh grid;
  std::vector<VertexHandle> corner_vertex(mesh.n_vertices());
  for (VertexHandle v : mesh.vertices()) corner_vertex[v.idx()] = grid.add_vertex(mesh.point(v));
  std::map<std::pair<int, int>, std::vector<VertexHandle>> side_points;
  // Point k (0..count) of the side from u to v.
  auto side_point = [&](VertexHandle u, VertexHandle v, long count, long k) {
    if (k == 0) return corner_vertex[u.idx()];
    if (k == count) return corner_vertex[v.idx()];
    const bool forward = u.idx() < v.idx();
    auto [it, added] = side_points.try_emplace(std::minmax(u.idx(), v.idx()));
    if (added) {
      const Eigen::Vector3d p = vertex_point(mesh, forward ? u : v), q = vertex_point(mesh, forward ? v : u);
      for (long i = 1; i < count; ++i) {
        const Eigen::Vector3d x = p + (q - p) * (static_cast<double>(i) / count);
        it->second.push_back(grid.add_vertex({x.x(), x.y(), x.z()}));
      }
    }
    return it->second[(forward ? k : count - k) - 1];
  };
  for (const Quad& q : layout.quads) {
    const long nu = n[q.side_class[0]], nv = n[q.side_class[1]];
    const auto& [a, d, b, c] = q.corner;  // u runs a->d (and c->b), v runs a->c (and d->b)
    const Eigen::Vector3d pa = vertex_point(mesh, a), pd = vertex_point(mesh, d), pb = vertex_point(mesh, b), pc = vertex_point(mesh, c);
    std::vector<VertexHandle> node((nu + 1) * (nv + 1));
    for (long j = 0; j <= nv; ++j)
      for (long i = 0; i <= nu; ++i) {
        VertexHandle& v = node[j * (nu + 1) + i];
        if (j == 0) v = side_point(a, d, nu, i);
        else if (j == nv) v = side_point(c, b, nu, i);
        else if (i == 0) v = side_point(a, c, nv, j);
        else if (i == nu) v = side_point(d, b, nv, j);
        else {
          const double s = static_cast<double>(i) / nu, t = static_cast<double>(j) / nv;
          // Piecewise linear over the two input triangles (a, d, b) for s >= t and (a, b, c)
          // for t >= s: every point lies on the input surface, also for a quad that is not
          // quite planar, and the sides stay straight.
          const Eigen::Vector3d x = s >= t ? Eigen::Vector3d(pa + s * (pd - pa) + t * (pb - pd))
                                           : Eigen::Vector3d(pa + t * (pc - pa) + s * (pb - pc));
          v = grid.add_vertex({x.x(), x.y(), x.z()});
        }
      }
    for (long j = 0; j < nv; ++j)
      for (long i = 0; i < nu; ++i) {
        const VertexHandle v00 = node[j * (nu + 1) + i], v10 = node[j * (nu + 1) + i + 1];
        const VertexHandle v01 = node[(j + 1) * (nu + 1) + i], v11 = node[(j + 1) * (nu + 1) + i + 1];
        const bool main_diagonal = (grid.point(v00) - grid.point(v11)).sqrnorm() <=
                                   (grid.point(v10) - grid.point(v01)).sqrnorm();
        const std::array<std::array<VertexHandle, 3>, 2> tris =
            main_diagonal ? std::array<std::array<VertexHandle, 3>, 2>{{{v00, v10, v11}, {v00, v11, v01}}}
                          : std::array<std::array<VertexHandle, 3>, 2>{{{v00, v10, v01}, {v10, v11, v01}}};
        for (const auto& t : tris)
          if (!grid.add_face(t[0], t[1], t[2]).is_valid()) return std::nullopt;
      }
  }
  return grid;
}

}  // namespace

long grid_face_count(const TriMesh& clean, double target_edge_m) {
  if (!(target_edge_m > 0)) return -1;
  const auto layout = quad_layout(clean);
  return layout ? face_count(*layout, class_divisions(*layout, target_edge_m)) : -1;
}

std::optional<TriMesh> grid_mesh(const TriMesh& clean, double target_edge_m, long max_faces) {
  if (!(target_edge_m > 0) || clean.n_faces() == 0) return std::nullopt;
  const auto layout = quad_layout(clean);
  if (!layout) return std::nullopt;
  const std::vector<long> n = class_divisions(*layout, target_edge_m);
  if (face_count(*layout, n) > max_faces) return std::nullopt;
  return build_grid(clean, *layout, n);
}

}  // namespace relrad
