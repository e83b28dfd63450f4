#include "mesh/primitives.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

namespace relrad {

namespace {

using Triangles = std::vector<std::array<int, 3>>;

/// Build a TriMesh from a vertex list and triangles (indices into points).
TriMesh to_mesh(const std::vector<Eigen::Vector3d>& points, const Triangles& triangles) {
  TriMesh mesh;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(points.size());
  for (const Eigen::Vector3d& p : points) handles.push_back(mesh.add_vertex({p.x(), p.y(), p.z()}));
  for (const auto& t : triangles) mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
  return mesh;
}

}  // namespace

TriMesh make_rectangle(const Eigen::Vector3d& corner, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v) {
  return to_mesh({corner, corner + u, corner + u + v, corner + v}, {{0, 1, 2}, {0, 2, 3}});
}

TriMesh make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max, bool inward) {
  // Corner i has x from bit 0, y from bit 1, z from bit 2. Quads are listed counter-clockwise
  // seen from outside, so their normals point out.
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 8; ++i)
    points.emplace_back((i & 1) ? max.x() : min.x(), (i & 2) ? max.y() : min.y(),
                        (i & 4) ? max.z() : min.z());
  const std::array<std::array<int, 4>, 6> quads = {{{0, 4, 6, 2},    // -x
                                                    {1, 3, 7, 5},    // +x
                                                    {0, 1, 5, 4},    // -y
                                                    {2, 6, 7, 3},    // +y
                                                    {0, 2, 3, 1},    // -z
                                                    {4, 5, 7, 6}}};  // +z
  Triangles triangles;
  for (const auto& q : quads) {
    triangles.push_back({q[0], q[1], q[2]});
    triangles.push_back({q[0], q[2], q[3]});
  }
  if (inward)
    for (auto& t : triangles) std::swap(t[1], t[2]);
  return to_mesh(points, triangles);
}

TriMesh make_sphere(const Eigen::Vector3d& center, double radius, double target_edge_m,
                    bool inward) {
  // Icosahedron on the unit sphere; each subdivision halves the edge (about 1.0515 radius at
  // level 0), so the level is the one whose edge is nearest the target on a log scale.
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> points = {{-1, phi, 0}, {1, phi, 0},   {-1, -phi, 0}, {1, -phi, 0},
                                         {0, -1, phi}, {0, 1, phi},   {0, -1, -phi}, {0, 1, -phi},
                                         {phi, 0, -1}, {phi, 0, 1},   {-phi, 0, -1}, {-phi, 0, 1}};
  for (auto& p : points) p.normalize();
  Triangles triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  const double level0_edge = (points[0] - points[11]).norm() * radius;
  int levels = 0;
  if (target_edge_m > 0)
    levels = std::clamp(static_cast<int>(std::lround(std::log2(level0_edge / target_edge_m))), 0, 9);
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, inserted] = midpoint.try_emplace(key, static_cast<int>(points.size()));
      if (inserted) points.push_back((points[a] + points[b]).normalized());
      return it->second;
    };
    Triangles finer;
    finer.reserve(4 * triangles.size());
    for (const auto& t : triangles) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      finer.push_back({t[0], ab, ca});
      finer.push_back({t[1], bc, ab});
      finer.push_back({t[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    triangles = std::move(finer);
  }
  for (auto& p : points) p = center + radius * p;
  if (inward)
    for (auto& t : triangles) std::swap(t[1], t[2]);
  return to_mesh(points, triangles);
}

TriMesh make_disk(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius,
                  double target_edge_m) {
  // Concentric rings k = 1..n of radius k R / n with 6k vertices each, joined by strips. The
  // outer polygon has m = 6n sides and area (m/2) R^2 sin(2 pi / m), short of pi R^2 by the
  // relative amount (2 pi / m)^2 / 6 to leading order (0.1% for m = 64).
  const int rings = std::max(1, static_cast<int>(std::ceil(
                                    radius / std::max(target_edge_m, 1e-12 * radius))));
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  std::vector<Eigen::Vector3d> points = {center};
  std::vector<int> ring_start = {0};
  for (int k = 1; k <= rings; ++k) {
    ring_start.push_back(static_cast<int>(points.size()));
    const double r = radius * k / rings;
    for (int j = 0; j < 6 * k; ++j) {
      const double angle = 2.0 * std::numbers::pi * j / (6.0 * k);
      points.push_back(center + r * (std::cos(angle) * a + std::sin(angle) * b));
    }
  }
  Triangles triangles;
  for (int k = 1; k <= rings; ++k) {
    // Walk the outer ring (6k vertices) and the inner ring (6(k-1), or the centre), advancing
    // whichever has the smaller next angle: a strip of 12k - 6 counter-clockwise triangles.
    const int outer_n = 6 * k, inner_n = std::max(1, 6 * (k - 1));
    auto outer = [&](int j) { return ring_start[k] + j % outer_n; };
    auto inner = [&](int j) { return k == 1 ? 0 : ring_start[k - 1] + j % inner_n; };
    int i = 0, o = 0;
    while (o < outer_n || (k > 1 && i < inner_n)) {
      const double next_outer = static_cast<double>(o + 1) / outer_n;
      const double next_inner = k == 1 ? 2.0 : static_cast<double>(i + 1) / inner_n;
      if (o < outer_n && next_outer <= next_inner) {
        triangles.push_back({inner(i), outer(o), outer(o + 1)});
        ++o;
      } else {
        triangles.push_back({inner(i), outer(o), inner(i + 1)});
        ++i;
      }
    }
  }
  return to_mesh(points, triangles);
}

void transform_mesh(TriMesh& mesh, const Transform& transform) {
  for (TriMesh::VertexHandle v : mesh.vertices()) {
    const TriMesh::Point& p = mesh.point(v);
    const Eigen::Vector3d q = transform * Eigen::Vector3d(p[0], p[1], p[2]);
    mesh.set_point(v, {q.x(), q.y(), q.z()});
  }
  if (transform.linear().determinant() < 0) {
    // A mirror reverses the winding; rebuild each face with reversed order so normals keep
    // pointing to the side they pointed to before the map.
    std::vector<std::array<TriMesh::VertexHandle, 3>> faces;
    for (TriMesh::FaceHandle f : mesh.faces()) {
      auto fv = mesh.fv_iter(f);
      const TriMesh::VertexHandle a = *fv++, b = *fv++, c = *fv;
      faces.push_back({a, c, b});
    }
    TriMesh flipped;
    for (TriMesh::VertexHandle v : mesh.vertices()) flipped.add_vertex(mesh.point(v));
    for (const auto& f : faces) flipped.add_face(f[0], f[1], f[2]);
    mesh = std::move(flipped);
  }
  if (mesh.has_face_normals()) mesh.update_normals();
}

}  // namespace relrad
