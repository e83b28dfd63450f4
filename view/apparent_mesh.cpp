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

/// Subdivision level of every face from the apparent directions of the patch vertices.
std::vector<int> face_levels(const PatchMesh& mesh, const ObserverFrame& frame,
                             const ApparentMeshOptions& options) {
  std::vector<Eigen::Vector3d> dir(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v)
    dir[v] = apparent_position(frame, mesh.point(v)).normalized();
  const double limit = options.max_edge_angle_deg * std::numbers::pi / 180.0;
  std::vector<int> wanted(mesh.face_count(), 0);
  for (int f = 0; f < mesh.face_count(); ++f) {
    auto t = mesh.triangle(f);
    double widest = 0.0;
    for (int e = 0; e < 3; ++e)
      widest = std::max(widest, angle_between(dir[t[e]], dir[t[(e + 1) % 3]]));
    // A vertex at the observer has no direction (NaN): subdivide that patch fully.
    if (!std::isfinite(widest)) widest = std::numbers::pi;
    wanted[f] = widest > limit ? static_cast<int>(std::ceil(std::log2(widest / limit))) : 0;
  }
  int cap = std::max(0, options.max_level);
  for (;; --cap) {
    long long triangles = 0;
    for (int w : wanted) triangles += 1LL << (2 * std::min(w, cap));
    if (triangles <= options.max_triangles || cap == 0) break;
  }
  for (int& w : wanted) w = std::min(w, cap);
  return wanted;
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
  MeshBuilder(const PatchMesh& mesh, ApparentMesh& out, int max_level)
      : m_mesh(mesh), m_out(out), m_max_level(max_level) {}

  void add_face(int face, int level) {
    const int n = 1 << level;
    const auto corner = m_mesh.triangle(face);
    std::vector<int> index((n + 1) * (n + 1), -1);
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i + j <= n; ++i)
        index[j * (n + 1) + i] = vertex(face, level, {n - i - j, i, j}, corner);
    auto at = [&](int i, int j) { return index[j * (n + 1) + i]; };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i) {
        push_triangle({at(i, j), at(i + 1, j), at(i, j + 1)}, face, level);
        if (i + j + 2 <= n)
          push_triangle({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, face, level);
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

  void push_triangle(std::array<int, 3> t, int face, int level) {
    m_out.triangles.push_back(t);
    m_out.triangle_patch.push_back(face);
    m_out.triangle_level.push_back(level);
  }

  const PatchMesh& m_mesh;
  ApparentMesh& m_out;
  int m_max_level;
  std::unordered_map<VertexKey, int, VertexKeyHash> m_shared;
};

}  // namespace

ApparentMesh build_apparent_mesh(const SceneView& view, const Shader& shader,
                                 const ObserverFrame& frame, const Camera* camera,
                                 const ApparentMeshOptions& options) {
  const PatchMesh& mesh = view.mesh();
  const std::vector<int> levels = face_levels(mesh, frame, options);
  const int top = levels.empty() ? 0 : *std::max_element(levels.begin(), levels.end());
  ApparentMesh out;
  out.camera_axes = camera != nullptr;
  MeshBuilder builder(mesh, out, top);
  for (int f = 0; f < mesh.face_count(); ++f) builder.add_face(f, levels[f]);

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
