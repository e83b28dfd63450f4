#include "view/apparent_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "radiosity/cie.hpp"
#include "view/observer_fields.hpp"
#include "view/tonemap.hpp"

namespace relrad {

namespace {

/// Angle between two directions, radians (atan2 form: accurate for small angles too).
double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

/// Key of the undirected patch edge (a, b), vertex ids of a mesh with `count` vertices.
long long edge_key(int a, int b, int count) {
  return static_cast<long long>(std::min(a, b)) * count + std::max(a, b);
}

}  // namespace

double apparent_bend(const ObserverFrame& frame, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d a = apparent_position(frame, p), b = apparent_position(frame, q);
  const Eigen::Vector3d normal = a.cross(b);
  const double scale = a.norm() * b.norm();
  // An end at the observer has no direction: the whole view may lie along the segment.
  if (!(scale > 0.0) || !std::isfinite(scale)) return std::numbers::pi;
  // Ends seen in one direction (a segment pointing at the observer): the chord is a point.
  const bool radial = normal.norm() <= 1e-12 * scale;
  double worst = 0.0;
  for (double t : {0.25, 0.5, 0.75}) {
    const Eigen::Vector3d m = apparent_position(frame, p + t * (q - p));
    const double length = m.norm();
    if (!(length > 0.0) || !std::isfinite(length)) return std::numbers::pi;
    worst = std::max(worst, radial ? angle_between(a, m)
                                   : std::asin(std::min(1.0, std::abs(normal.dot(m)) /
                                                                 (normal.norm() * length))));
  }
  return worst;
}

namespace {

/// The level L (2^L equal pieces) at which every piece of the scene segment p-q bends by at
/// most limit (radians) as seen, found by halving only the pieces that bend more; max_level at
/// most.
int bend_level(const ObserverFrame& frame, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
               double limit, int max_level, int depth = 0) {
  if (depth >= max_level || apparent_bend(frame, p, q) <= limit) return depth;
  const Eigen::Vector3d mid = 0.5 * (p + q);
  return std::max(bend_level(frame, p, mid, limit, max_level, depth + 1),
                  bend_level(frame, mid, q, limit, max_level, depth + 1));
}

/// Subdivision levels: per undirected patch edge (edge_key), the level its bend needs, and per
/// face the least level of its three edges (a face is split no finer than its straightest
/// edge; its finer edges are met by fans, see MeshBuilder::add_cell).
struct Levels {
  std::vector<int> face;
  std::unordered_map<long long, int> edge;
};

/// Triangles the builder makes for a face at level f with edge levels e (fans add about one
/// triangle per extra edge point).
long long triangle_estimate(int f, const std::array<int, 3>& e) {
  long long count = 1LL << (2 * f);
  for (int level : e) count += (1LL << level) - (1LL << f);
  return count;
}

Levels subdivision_levels(const PatchMesh& mesh, const ObserverFrame& frame,
                          const ApparentMeshOptions& options) {
  const double limit = options.max_edge_angle_deg * std::numbers::pi / 180.0;
  std::vector<std::array<int, 2>> ends;
  std::unordered_map<long long, int> index;
  std::vector<std::array<int, 3>> face_edges(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int z = 0; z < 3; ++z) {  // edge z is opposite corner z, as in MeshBuilder
      const int a = t[(z + 1) % 3], b = t[(z + 2) % 3];
      auto [it, added] = index.try_emplace(edge_key(a, b, mesh.vertex_count()),
                                           static_cast<int>(ends.size()));
      if (added) ends.push_back({a, b});
      face_edges[f][z] = it->second;
    }
  }
  std::vector<int> wanted(ends.size());
  const int top = std::max(0, options.max_level);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, ends.size()), [&](const auto& r) {
    for (size_t e = r.begin(); e != r.end(); ++e)
      wanted[e] = bend_level(frame, mesh.point(ends[e][0]), mesh.point(ends[e][1]), limit, top);
  });
  // Lower the cap until the mesh fits max_triangles.
  int cap = top;
  for (;; --cap) {
    long long triangles = 0;
    for (const auto& fe : face_edges) {
      std::array<int, 3> e{};
      for (int z = 0; z < 3; ++z) e[z] = std::min(wanted[fe[z]], cap);
      triangles += triangle_estimate(std::min({e[0], e[1], e[2]}), e);
    }
    if (triangles <= options.max_triangles || cap == 0) break;
  }
  Levels levels;
  levels.face.resize(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto& fe = face_edges[f];
    levels.face[f] = std::min({wanted[fe[0]], wanted[fe[1]], wanted[fe[2]], cap});
  }
  for (const auto& [key, e] : index) levels.edge[key] = std::min(wanted[e], cap);
  return levels;
}

/// Identity of a subdivision vertex shared between faces: (material, lower vertex id, higher
/// vertex id or -1 for a corner, position along the edge in units of 2^-max_level).
struct VertexKey {
  int material, lo, hi;
  long long step;
  bool operator==(const VertexKey&) const = default;
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    size_t h = std::hash<long long>()(k.step);
    for (int x : {k.material, k.lo, k.hi}) h = h * 1000003u ^ std::hash<int>()(x);
    return h;
  }
};

/// Topology and scene-frame points; shading and apparent positions come later, in parallel.
class MeshBuilder {
 public:
  /// edge_levels: every patch edge's level (edge_key), at least that of the faces beside it.
  MeshBuilder(const PatchMesh& mesh, ApparentMesh& out,
              const std::unordered_map<long long, int>& edge_levels, int max_level)
      : m_mesh(mesh), m_out(out), m_edge_levels(edge_levels), m_max_level(max_level) {}

  /// Split the face into 4^level triangles; grid points are barycentric k = (n - i - j, i, j)
  /// over n = 2^level. Face edge z is the one where k[z] = 0.
  void add_face(int face, int level) {
    const int n = 1 << level;
    const auto corner = m_mesh.triangle(face);
    m_grid.assign((n + 1) * (n + 1), -1);
    std::array<int, 3> edge_level{};
    for (int z = 0; z < 3; ++z)
      edge_level[z] = m_edge_levels.at(
          edge_key(corner[(z + 1) % 3], corner[(z + 2) % 3], m_mesh.vertex_count()));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i) {
        add_cell(face, level, {{{i, j}, {i + 1, j}, {i, j + 1}}}, corner, edge_level);
        if (i + j + 2 <= n)
          add_cell(face, level, {{{i + 1, j}, {i + 1, j + 1}, {i, j + 1}}}, corner, edge_level);
      }
  }

  /// (u, v) of every vertex in its patch, as in Hit.
  std::vector<Eigen::Vector2f> uv;

 private:
  int vertex(int face, int level, std::array<int, 3> k, const std::array<int, 3>& corner) {
    const int n = 1 << level;
    std::array<int, 3> nonzero{};
    int count = 0;
    for (int c = 0; c < 3; ++c)
      if (k[c] != 0) nonzero[count++] = c;
    if (count < 3) {
      const int p = corner[nonzero[0]];
      const int q = count == 2 ? corner[nonzero[1]] : -1;
      const bool swap = q >= 0 && q < p;
      const int hi_weight = count == 2 ? k[swap ? nonzero[0] : nonzero[1]] : 0;
      const VertexKey key{m_mesh.material(face), swap ? q : p, swap ? p : q,
                          static_cast<long long>(hi_weight) << (m_max_level - level)};
      auto [it, added] = m_shared.try_emplace(key, static_cast<int>(m_out.vertex_patch.size()));
      if (!added) return it->second;
    }
    const Eigen::Vector3d point = (k[0] * m_mesh.point(corner[0]) + k[1] * m_mesh.point(corner[1]) +
                                   k[2] * m_mesh.point(corner[2])) /
                                  n;
    m_out.vertex_patch.push_back(face);
    m_out.scene_position_m.push_back(point);
    uv.emplace_back(static_cast<float>(k[1]) / n, static_cast<float>(k[2]) / n);
    return static_cast<int>(m_out.vertex_patch.size()) - 1;
  }

  using GridPoint = std::array<int, 2>;  // (i, j)

  std::array<int, 3> barycentric(GridPoint p, int n) const { return {n - p[0] - p[1], p[0], p[1]}; }

  /// One grid triangle (counter-clockwise as the face). Its edges on a face edge split finer
  /// than `level` get that edge's points, and the cell becomes a fan: from the opposite corner
  /// if one edge is split, else from the cell's centre.
  void add_cell(int face, int level, const std::array<GridPoint, 3>& cell,
                const std::array<int, 3>& corner, const std::array<int, 3>& edge_level) {
    const int n = 1 << level;
    std::vector<int> ring;  // the cell's boundary, counter-clockwise
    int split_edges = 0, split_at = 0;
    for (int e = 0; e < 3; ++e) {
      const std::array<int, 3> a = barycentric(cell[e], n), b = barycentric(cell[(e + 1) % 3], n);
      int& cached = m_grid[cell[e][1] * (n + 1) + cell[e][0]];
      if (cached < 0) cached = vertex(face, level, a, corner);
      ring.push_back(cached);
      int fine = level;
      for (int z = 0; z < 3; ++z)
        if (a[z] == 0 && b[z] == 0) fine = std::max(fine, edge_level[z]);
      if (fine == level) continue;
      ++split_edges;
      split_at = static_cast<int>(ring.size()) - 1;
      const int m = 1 << (fine - level);
      for (int t = 1; t < m; ++t) {
        std::array<int, 3> k{};
        for (int c = 0; c < 3; ++c) k[c] = a[c] * (m - t) + b[c] * t;
        ring.push_back(vertex(face, fine, k, corner));
      }
    }
    const int size = static_cast<int>(ring.size());
    if (split_edges == 0) {
      push_triangle({ring[0], ring[1], ring[2]}, face, level);
    } else if (split_edges == 1) {
      // The corner before the split edge's start is opposite it.
      const int apex = ring[(split_at + size - 1) % size];
      for (int t = 0; t + 2 < size; ++t)
        push_triangle({apex, ring[(split_at + t) % size], ring[(split_at + t + 1) % size]}, face,
                      level);
    } else {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const GridPoint& p : cell) {
        const std::array<int, 3> k = barycentric(p, n);
        centre += Eigen::Vector3d(k[0], k[1], k[2]) / (3.0 * n);
      }
      const int mid = interior_vertex(face, centre, corner);
      for (int t = 0; t < size; ++t) push_triangle({mid, ring[t], ring[(t + 1) % size]}, face, level);
    }
  }

  /// A vertex of this face alone at barycentric coordinates w (summing to 1).
  int interior_vertex(int face, const Eigen::Vector3d& w, const std::array<int, 3>& corner) {
    m_out.vertex_patch.push_back(face);
    m_out.scene_position_m.push_back(w[0] * m_mesh.point(corner[0]) +
                                     w[1] * m_mesh.point(corner[1]) +
                                     w[2] * m_mesh.point(corner[2]));
    uv.emplace_back(static_cast<float>(w[1]), static_cast<float>(w[2]));
    return static_cast<int>(m_out.vertex_patch.size()) - 1;
  }

  void push_triangle(std::array<int, 3> t, int face, int level) {
    m_out.triangles.push_back(t);
    m_out.triangle_patch.push_back(face);
    m_out.triangle_level.push_back(level);
  }

  const PatchMesh& m_mesh;
  ApparentMesh& m_out;
  const std::unordered_map<long long, int>& m_edge_levels;
  int m_max_level;
  std::vector<int> m_grid;  // the current face's grid vertices, (n + 1)^2, -1 = not made yet
  std::unordered_map<VertexKey, int, VertexKeyHash> m_shared;
};

}  // namespace

ApparentMesh build_apparent_mesh(const SceneView& view, const Shader& shader,
                                 const ObserverFrame& frame, const Camera* camera,
                                 const ApparentMeshOptions& options) {
  const PatchMesh& mesh = view.mesh();
  const Levels levels = subdivision_levels(mesh, frame, options);
  int top = 0;
  for (const auto& [key, level] : levels.edge) top = std::max(top, level);
  ApparentMesh out;
  out.camera_axes = camera != nullptr;
  MeshBuilder builder(mesh, out, levels.edge, top);
  for (int f = 0; f < mesh.face_count(); ++f) builder.add_face(f, levels.face[f]);

  const size_t n = out.vertex_patch.size();
  out.positions.resize(n);
  out.doppler.resize(n);
  out.xyz.resize(n);
  out.linear_srgb.resize(n);
  const Aberration aberration(frame.beta());
  const Eigen::Vector3d eye = frame.origin().x_m;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const Eigen::Vector3d& p = out.scene_position_m[v];
      const Eigen::Vector3d d_scene = (p - eye).normalized();
      const double doppler = aberration.doppler_from_scene(-d_scene);
      const Hit hit{out.vertex_patch[v], static_cast<float>((p - eye).norm()), builder.uv[v].x(),
                    builder.uv[v].y()};
      out.doppler[v] = doppler;
      out.xyz[v] = shader.shade(hit, d_scene, doppler).xyz;
      out.linear_srgb[v] = bring_into_gamut(xyz_to_linear_srgb(out.xyz[v]));
      const Eigen::Vector3d x = apparent_position(frame, p);
      out.positions[v] = camera ? Eigen::Vector3d(x.dot(camera->right()), x.dot(camera->up()),
                                                  -x.dot(camera->forward()))
                                : x;
    }
  });
  return out;
}

}  // namespace relrad
