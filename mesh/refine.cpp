#include "mesh/refine.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

namespace relrad {

namespace {

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return static_cast<std::uint64_t>(lo) << 32 | hi;
}

/// A face's corners rotated so that the newest vertex is last: (a, b, c), refinement edge
/// (a, b). A rotation keeps the orientation.
std::array<int, 3> rotated(const PatchMesh& mesh, int f) {
  const std::array<int, 3> t = mesh.triangle(f);
  const int c = mesh.newest(f);
  return {t[(c + 1) % 3], t[(c + 2) % 3], t[c]};
}

/// The edges to bisect: every edge of a marked face, closed under "a face with a bisected
/// edge also bisects its refinement edge", which is what makes the result conforming.
class EdgeMarks {
 public:
  explicit EdgeMarks(const PatchMesh& mesh) : m_mesh(mesh), m_neighbours(edge_neighbours(mesh)) {}

  void close(std::span<const unsigned char> marked) {
    std::vector<std::pair<int, int>> work;  // (face, edge k) whose edge was just marked
    for (int f = 0; f < m_mesh.face_count(); ++f)
      if (marked[f])
        for (int k = 0; k < 3; ++k) mark(f, k, work);
    while (!work.empty()) {
      const auto [f, k] = work.back();
      work.pop_back();
      mark(f, refinement_edge(f), work);
      const int g = m_neighbours[f][k];
      if (g >= 0) mark(g, refinement_edge(g), work);
    }
  }

  bool marked(int a, int b) const { return m_midpoint.count(edge_key(a, b)) != 0; }
  /// The midpoint vertex of a marked edge (-1 until made).
  int& midpoint(int a, int b) { return m_midpoint.at(edge_key(a, b)); }

 private:
  // Edge k of a face runs from corner k to corner k+1; the refinement edge is opposite the
  // newest corner.
  int refinement_edge(int f) const { return (m_mesh.newest(f) + 1) % 3; }
  void mark(int f, int k, std::vector<std::pair<int, int>>& work) {
    const auto t = m_mesh.triangle(f);
    if (m_midpoint.emplace(edge_key(t[k], t[(k + 1) % 3]), -1).second) work.emplace_back(f, k);
  }

  const PatchMesh& m_mesh;
  std::vector<std::array<int, 3>> m_neighbours;
  std::unordered_map<std::uint64_t, int> m_midpoint;  // marked edge -> vertex
};

/// One surface's refined triangles in local vertex indices, with the parent of each.
struct SurfaceOut {
  TriMesh mesh;
  std::vector<int> parent;
  std::vector<int> newest_vertex;  // local index of each triangle's newest vertex
};

/// Vertex ids during the split: the old mesh's ids, then new midpoints numbered from the old
/// vertex count on (one id space for the whole mesh, so edge keys never collide).
class Bisector {
 public:
  /// The surface owns old vertices [first, end); its new midpoints are ids new_base, ...
  Bisector(const PatchMesh& mesh, EdgeMarks& marks, int first, int end, int new_base,
           SurfaceOut& out)
      : m_mesh(mesh), m_marks(marks), m_first(first), m_end(end), m_new_base(new_base),
        m_out(out) {}

  int local(int id) const {
    if (id >= m_new_base) return m_end - m_first + (id - m_new_base);
    if (id >= m_first && id < m_end) return id - m_first;
    throw std::logic_error("refine_marked: a face uses a vertex of another surface");
  }
  int new_vertices() const { return static_cast<int>(m_out.mesh.n_vertices()) - (m_end - m_first); }

  /// Bisect (a, b, c) (global ids, newest c) while its refinement edge is marked; emit leaves.
  void split(std::array<int, 3> t, int parent) {
    const auto [a, b, c] = t;
    if (!m_marks.marked(a, b)) {
      std::array<TriMesh::VertexHandle, 3> v;
      for (int k = 0; k < 3; ++k) v[k] = TriMesh::VertexHandle(local(t[k]));
      if (!m_out.mesh.add_face(v[0], v[1], v[2]).is_valid()) {
        // A face the input already held apart (PatchMesh::append's non-manifold fallback):
        // it keeps vertices of its own here too. A copy: add_vertex may reallocate.
        for (auto& h : v) h = m_out.mesh.add_vertex(TriMesh::Point(m_out.mesh.point(h)));
        m_out.mesh.add_face(v[0], v[1], v[2]);
      }
      m_out.parent.push_back(parent);
      m_out.newest_vertex.push_back(local(c));
      return;
    }
    int& m = m_marks.midpoint(a, b);
    if (m < 0) {
      // Marked edges are edges of the old mesh, so a and b are old vertices.
      const Eigen::Vector3d p = 0.5 * (m_mesh.point(a) + m_mesh.point(b));
      m = m_new_base + new_vertices();
      m_out.mesh.add_vertex(TriMesh::Point(p.x(), p.y(), p.z()));
    }
    split({c, a, m}, parent);
    split({b, c, m}, parent);
  }

 private:
  const PatchMesh& m_mesh;
  EdgeMarks& m_marks;
  int m_first, m_end, m_new_base;
  SurfaceOut& m_out;
};

}  // namespace

std::vector<std::array<int, 3>> edge_neighbours(const PatchMesh& mesh) {
  std::unordered_map<std::uint64_t, std::pair<int, int>> first;  // edge -> (face, k)
  std::vector<std::array<int, 3>> out(mesh.face_count(), {-1, -1, -1});
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int k = 0; k < 3; ++k) {
      const auto [it, fresh] = first.try_emplace(edge_key(t[k], t[(k + 1) % 3]), f, k);
      if (fresh) continue;
      out[f][k] = it->second.first;
      out[it->second.first][it->second.second] = f;
    }
  }
  return out;
}

RefinedMesh refine_marked(const PatchMesh& mesh, std::span<const unsigned char> marked) {
  EdgeMarks marks(mesh);
  marks.close(marked);
  RefinedMesh out;
  std::vector<int> patch;
  std::vector<unsigned char> newest;
  const int surfaces = static_cast<int>(mesh.surface_names().size());
  int face = 0, new_base = mesh.vertex_count();
  for (int s = 0; s < surfaces; ++s) {
    const int first = mesh.surface_first_vertex(s);
    const int end = s + 1 < surfaces ? mesh.surface_first_vertex(s + 1) : mesh.vertex_count();
    SurfaceOut part;
    for (int v = first; v < end; ++v) {
      const Eigen::Vector3d p = mesh.point(v);
      part.mesh.add_vertex(TriMesh::Point(p.x(), p.y(), p.z()));
    }
    Bisector bisector(mesh, marks, first, end, new_base, part);
    int material = 0;
    for (; face < mesh.face_count() && mesh.surface(face) == s; ++face) {
      material = mesh.material(face);
      bisector.split(rotated(mesh, face), face);
    }
    new_base += bisector.new_vertices();
    const int first_face = out.mesh.face_count();
    out.mesh.append(part.mesh, material, mesh.surface_names()[s]);
    for (std::size_t k = 0; k < part.parent.size(); ++k) {
      // append may rotate a triangle's corners (and copies held-apart ones): find the newest
      // vertex by its position.
      const auto t = out.mesh.triangle(first_face + static_cast<int>(k));
      const TriMesh::Point& q = part.mesh.point(TriMesh::VertexHandle(part.newest_vertex[k]));
      const Eigen::Vector3d want(q[0], q[1], q[2]);
      newest.push_back(static_cast<unsigned char>(out.mesh.point(t[0]) == want   ? 0
                                                  : out.mesh.point(t[1]) == want ? 1
                                                                                 : 2));
      patch.push_back(mesh.patch(part.parent[k]));
      out.parent.push_back(part.parent[k]);
    }
  }
  out.mesh.set_patches(std::move(patch));
  out.mesh.set_newest(std::move(newest));
  return out;
}

RefinedMesh refine_levels(const PatchMesh& mesh, std::span<const unsigned char> levels) {
  if (std::all_of(levels.begin(), levels.end(), [](unsigned char l) { return l <= 1; }))
    return refine_marked(mesh, levels);
  RefinedMesh out{mesh, std::vector<int>(mesh.face_count())};
  for (int f = 0; f < mesh.face_count(); ++f) out.parent[f] = f;
  std::vector<unsigned char> left(levels.begin(), levels.end());
  // Each pass takes one split off every face that has any left, so at most max(levels) passes.
  while (std::any_of(left.begin(), left.end(), [](unsigned char l) { return l > 0; })) {
    RefinedMesh next = refine_marked(out.mesh, left);
    std::vector<unsigned char> next_left(next.parent.size());
    std::vector<int> next_parent(next.parent.size());
    for (std::size_t k = 0; k < next.parent.size(); ++k) {
      const unsigned char l = left[next.parent[k]];
      next_left[k] = l > 0 ? static_cast<unsigned char>(l - 1) : 0;
      next_parent[k] = out.parent[next.parent[k]];
    }
    out = {std::move(next.mesh), std::move(next_parent)};
    left = std::move(next_left);
  }
  return out;
}

}  // namespace relrad
