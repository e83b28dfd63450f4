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

/// A patch edge's split: its interior points in order from its lower vertex id, as steps of
/// 2^-unit of its length (unit = ApparentMeshOptions::max_level), with the depth at which each
/// was made (1 = the midpoint, 2 = the quarter points, ...). The points of depth <= c are the
/// split capped at level c: a point exists only where every coarser point around it does.
struct EdgeSplit {
  std::vector<long long> steps;
  std::vector<int> depth;

  /// Points made at depth c or less.
  long long points(int c) const {
    return std::count_if(depth.begin(), depth.end(), [c](int d) { return d <= c; });
  }
  /// The largest level d <= c whose 2^d equal pieces all appear (every point of depth <= d).
  int complete_level(int c) const {
    std::vector<long long> made(c + 2, 0);
    for (int d : depth)
      if (d <= c) ++made[d];
    int level = 0;
    while (level < c && made[level + 1] == (1LL << level)) ++level;
    return level;
  }
  /// The split capped at level c: its points of depth c or less.
  EdgeSplit capped(int c) const {
    EdgeSplit out;
    for (size_t i = 0; i < steps.size(); ++i)
      if (depth[i] <= c) {
        out.steps.push_back(steps[i]);
        out.depth.push_back(depth[i]);
      }
    return out;
  }
};

/// Halve the piece p-q (steps s0..s1 of its edge, made at `depth`) while it bends by more than
/// limit (radians) as seen, at most to max_level; appends the points in order along the edge.
void split_edge(const ObserverFrame& frame, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                long long s0, long long s1, int depth, double limit, int max_level,
                EdgeSplit& out) {
  if (depth >= max_level || apparent_bend(frame, p, q) <= limit) return;
  const Eigen::Vector3d mid = 0.5 * (p + q);
  const long long sm = (s0 + s1) / 2;
  split_edge(frame, p, mid, s0, sm, depth + 1, limit, max_level, out);
  out.steps.push_back(sm);
  out.depth.push_back(depth + 1);
  split_edge(frame, mid, q, sm, s1, depth + 1, limit, max_level, out);
}

/// Subdivision: per undirected patch edge (edge_key), its split; per face the level of its
/// interior grid, the least complete level of its three edges (a face is split no finer than
/// its straightest edge; its edges' other points are met by fans, see MeshBuilder::add_cell).
struct Levels {
  std::vector<int> face;
  std::unordered_map<long long, EdgeSplit> edge;
};

/// Triangles the builder makes for a face at level f whose edges carry `points` interior
/// points (fans add about one triangle per point beyond the grid's 2^f - 1 per edge).
long long triangle_estimate(int f, const std::array<long long, 3>& points) {
  long long count = 1LL << (2 * f);
  for (long long p : points) count += p + 1 - (1LL << f);
  return count;
}

Levels subdivision_levels(const PatchMesh& mesh, const ObserverFrame& frame,
                          const ApparentMeshOptions& options) {
  const double limit = options.max_edge_angle_deg * std::numbers::pi / 180.0;
  const int unit = std::max(0, options.max_level);
  std::vector<std::array<int, 2>> ends;  // (lower, higher vertex id)
  std::unordered_map<long long, int> index;
  std::vector<std::array<int, 3>> face_edges(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int z = 0; z < 3; ++z) {  // edge z is opposite corner z, as in MeshBuilder
      const int a = t[(z + 1) % 3], b = t[(z + 2) % 3];
      auto [it, added] = index.try_emplace(edge_key(a, b, mesh.vertex_count()),
                                           static_cast<int>(ends.size()));
      if (added) ends.push_back({std::min(a, b), std::max(a, b)});
      face_edges[f][z] = it->second;
    }
  }
  std::vector<EdgeSplit> split(ends.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, ends.size()), [&](const auto& r) {
    for (size_t e = r.begin(); e != r.end(); ++e)
      split_edge(frame, mesh.point(ends[e][0]), mesh.point(ends[e][1]), 0, 1LL << unit, 0, limit,
                 unit, split[e]);
  });
  // Lower the cap until the mesh fits max_triangles.
  int cap = unit;
  std::vector<int> complete(split.size());  // per edge, at the cap the loop ends with
  for (;; --cap) {
    std::vector<long long> points(split.size());
    for (size_t e = 0; e < split.size(); ++e) {
      points[e] = split[e].points(cap);
      complete[e] = split[e].complete_level(cap);
    }
    long long triangles = 0;
    for (const auto& fe : face_edges)
      triangles += triangle_estimate(
          std::min({complete[fe[0]], complete[fe[1]], complete[fe[2]]}),
          {points[fe[0]], points[fe[1]], points[fe[2]]});
    if (triangles <= options.max_triangles || cap == 0) break;
  }
  Levels levels;
  levels.face.resize(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto& fe = face_edges[f];
    levels.face[f] = std::min({complete[fe[0]], complete[fe[1]], complete[fe[2]]});
  }
  for (const auto& [key, e] : index) levels.edge.emplace(key, split[e].capped(cap));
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
  /// edges: every patch edge's split (edge_key), with steps in units of 2^-unit of its length;
  /// it holds at least the grid points of the faces beside it.
  MeshBuilder(const PatchMesh& mesh, ApparentMesh& out,
              const std::unordered_map<long long, EdgeSplit>& edges, int unit)
      : m_mesh(mesh), m_out(out), m_edges(edges), m_max_level(unit) {}

  /// Split the face into 4^level triangles; grid points are barycentric k = (n - i - j, i, j)
  /// over n = 2^level. Face edge z is the one where k[z] = 0.
  void add_face(int face, int level) {
    const int n = 1 << level;
    const auto corner = m_mesh.triangle(face);
    m_grid.assign((n + 1) * (n + 1), -1);
    std::array<const EdgeSplit*, 3> edge{};
    for (int z = 0; z < 3; ++z)
      edge[z] = &m_edges.at(
          edge_key(corner[(z + 1) % 3], corner[(z + 2) % 3], m_mesh.vertex_count()));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i) {
        add_cell(face, level, {{{i, j}, {i + 1, j}, {i, j + 1}}}, corner, edge);
        if (i + j + 2 <= n)
          add_cell(face, level, {{{i + 1, j}, {i + 1, j + 1}, {i, j + 1}}}, corner, edge);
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

  /// One grid triangle (counter-clockwise as the face). Its edges on a face edge whose split
  /// has points between the cell's corners get those points, and the cell becomes a fan: from
  /// the opposite corner if one edge has points, else from the cell's centre.
  void add_cell(int face, int level, const std::array<GridPoint, 3>& cell,
                const std::array<int, 3>& corner, const std::array<const EdgeSplit*, 3>& edge) {
    const int n = 1 << level;
    std::vector<int> ring;  // the cell's boundary, counter-clockwise
    int split_edges = 0, split_at = 0;
    for (int e = 0; e < 3; ++e) {
      const std::array<int, 3> a = barycentric(cell[e], n), b = barycentric(cell[(e + 1) % 3], n);
      int& cached = m_grid[cell[e][1] * (n + 1) + cell[e][0]];
      if (cached < 0) cached = vertex(face, level, a, corner);
      ring.push_back(cached);
      for (int z = 0; z < 3; ++z) {
        if (a[z] != 0 || b[z] != 0) continue;
        const int start = static_cast<int>(ring.size()) - 1;
        if (add_edge_points(face, level, a, b, z, corner, *edge[z], ring)) {
          ++split_edges;
          split_at = start;
        }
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

  /// Appends to ring the points of face edge z's split strictly between the cell's corners a
  /// and b (barycentric at `level`), in order from a to b; whether there were any.
  bool add_edge_points(int face, int level, const std::array<int, 3>& a,
                       const std::array<int, 3>& b, int z, const std::array<int, 3>& corner,
                       const EdgeSplit& split, std::vector<int>& ring) {
    const int c0 = (z + 1) % 3, c1 = (z + 2) % 3;
    const int lo = corner[c0] < corner[c1] ? c0 : c1, hi = lo == c0 ? c1 : c0;
    const int shift = m_max_level - level;
    const long long sa = static_cast<long long>(a[hi]) << shift;
    const long long sb = static_cast<long long>(b[hi]) << shift;
    const long long unit = 1LL << m_max_level;
    const std::vector<long long>& s = split.steps;
    const size_t before = ring.size();
    const auto add = [&](long long step) {
      std::array<int, 3> k{};
      k[lo] = static_cast<int>(unit - step);
      k[hi] = static_cast<int>(step);
      ring.push_back(vertex(face, m_max_level, k, corner));
    };
    if (sa < sb) {
      for (auto it = std::upper_bound(s.begin(), s.end(), sa); it != s.end() && *it < sb; ++it)
        add(*it);
    } else {
      for (auto it = std::lower_bound(s.begin(), s.end(), sa); it != s.begin() && *(it - 1) > sb;)
        add(*--it);
    }
    return ring.size() > before;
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
  const std::unordered_map<long long, EdgeSplit>& m_edges;
  int m_max_level;  // the unit of edge steps: 2^-m_max_level of an edge
  std::vector<int> m_grid;  // the current face's grid vertices, (n + 1)^2, -1 = not made yet
  std::unordered_map<VertexKey, int, VertexKeyHash> m_shared;
};

}  // namespace

ApparentMesh build_apparent_mesh(const SceneView& view, const Shader& shader,
                                 const ObserverFrame& frame, const Camera* camera,
                                 const ApparentMeshOptions& options) {
  const PatchMesh& mesh = view.mesh();
  const Levels levels = subdivision_levels(mesh, frame, options);
  ApparentMesh out;
  out.camera_axes = camera != nullptr;
  MeshBuilder builder(mesh, out, levels.edge, std::max(0, options.max_level));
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
