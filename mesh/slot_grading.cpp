// Grading lines of lit slots (see slot_grading.hpp and contact_mesh.hpp, grading_lines).
#include "mesh/slot_grading.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "mesh/mesh_cleanup.hpp"

namespace relrad {

namespace {

/// Grading lines of the mouth a -> b (2D) into the side inward (unit): the mouth moved by
/// gap_m x 2^k, k = -1..5 (at least 4 tolerance_m: an edge that short is near what the range
/// check refuses), each cut to its pieces on the plane's triangles and under the cover.
void add_grading(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& inward,
                 double gap_m, const PlaneFrame& plane, const Triangles2d& triangles,
                 const Triangles2d& cover, double tolerance_m, std::vector<GradingLine>& out) {
  for (int k = -1; k <= 5; ++k) {
    const double offset = gap_m * std::ldexp(1.0, k);
    if (!(offset >= 4.0 * tolerance_m)) continue;
    const Eigen::Vector2d p = a + offset * inward, q = b + offset * inward;
    for (const auto& [t0, t1] : pieces_on(p, q, triangles, tolerance_m)) {
      const Eigen::Vector2d p1 = p + t0 * (q - p), q1 = p + t1 * (q - p);
      for (const auto& [s0, s1] : pieces_on(p1, q1, cover, tolerance_m)) {
        const Eigen::Vector2d from = p1 + s0 * (q1 - p1), to = p1 + s1 * (q1 - p1);
        out.push_back({{plane.to_3d(from.x(), from.y()), plane.to_3d(to.x(), to.y())}, offset});
      }
    }
  }
}

}  // namespace

void slot_grading(const TriMesh& surface, const PlaneFrame& plane, const Triangles2d& triangles,
                  const TriMesh& other, const std::vector<unsigned char>& over, const SurfaceIndex& index,
                  int cover_surface, int own_surface, double tolerance_m, std::vector<GradingLine>& out) {
  Triangles2d cover;
  double gap = 0.0;
  for (TriMesh::FaceHandle f : other.faces()) {
    if (!over[f.idx()]) continue;
    const auto [a, b, c] = face_points(other, f);
    cover.push_back({plane.to_2d(a), plane.to_2d(b), plane.to_2d(c)});
    gap = std::max(gap, std::abs(plane.height(a)));
  }
  if (cover.empty() || cover.size() > max_cover_faces) return;
  // The emitters that can light a mouth: surfaces other than the cover (a lamp's slot sees its
  // back) and the plane's own.
  std::vector<Eigen::AlignedBox3d> emitters;
  for (std::size_t e = 0; e < index.emits.size(); ++e)
    if (index.emits[e] && static_cast<int>(e) != cover_surface && static_cast<int>(e) != own_surface &&
        !index.bounds[e].isEmpty())
      emitters.push_back(index.bounds[e]);
  if (emitters.empty()) return;
  // A mouth: an edge with its inside (probed gap / 2 off its middle) on the plane and under
  // the cover, its outside not under it.
  auto mouth = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a;
    if (!(d.norm() > 4.0 * tolerance_m)) return;
    // Lit by an emitter next to it: its box within 8 gaps of the mouth's middle (a slot's end,
    // which runs from the glass into the room, is not).
    const Eigen::Vector2d middle = (a + b) / 2;
    const Eigen::Vector3d middle_3d = plane.to_3d(middle.x(), middle.y());
    if (std::none_of(emitters.begin(), emitters.end(),
                     [&](const Eigen::AlignedBox3d& box) { return box.exteriorDistance(middle_3d) <= 8.0 * gap; }))
      return;
    const Eigen::Vector2d normal = Eigen::Vector2d(-d.y(), d.x()).normalized();
    auto in_slot = [&](const Eigen::Vector2d& x) { return covered_by(x, triangles) && covered_by(x, cover); };
    for (const double side : {1.0, -1.0})
      if (in_slot(middle + side * 0.5 * gap * normal) && !in_slot(middle - side * 0.5 * gap * normal))
        add_grading(a, b, side * normal, gap, plane, triangles, cover, tolerance_m, out);
  };
  for (TriMesh::HalfedgeHandle h : other.halfedges()) {  // the overlay's outline
    const TriMesh::FaceHandle f = other.face_handle(h), g = other.opposite_face_handle(h);
    const bool in_f = f.is_valid() && over[f.idx()], in_g = g.is_valid() && over[g.idx()];
    if (!in_f || in_g) continue;
    mouth(plane.to_2d(vertex_point(other, other.from_vertex_handle(h))),
          plane.to_2d(vertex_point(other, other.to_vertex_handle(h))));
  }
  for (TriMesh::HalfedgeHandle h : surface.halfedges())  // the plane's edges under the cover
    if (surface.is_boundary(h))
      mouth(plane.to_2d(vertex_point(surface, surface.from_vertex_handle(h))),
            plane.to_2d(vertex_point(surface, surface.to_vertex_handle(h))));
}

std::vector<GradingLine> kept_grading(std::span<const GradingLine> grading, const std::vector<Segment>& lines,
                                      const PlaneFrame& plane, double target_m) {
  std::vector<GradingLine> sorted;
  for (const GradingLine& g : grading)
    if (g.offset_m <= 0.5 * target_m) sorted.push_back(g);
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.offset_m < b.offset_m; });
  std::vector<Segment2d> taken;
  for (const Segment& l : lines) taken.push_back({plane.to_2d(l[0]), plane.to_2d(l[1])});
  const double cos_parallel = std::cos(std::numbers::pi / 180.0);
  std::vector<GradingLine> kept;
  for (const GradingLine& g : sorted) {
    const Eigen::Vector2d a = plane.to_2d(g.line[0]), b = plane.to_2d(g.line[1]);
    const Eigen::Vector2d u = (b - a).normalized();
    const bool beside = std::any_of(taken.begin(), taken.end(), [&](const auto& l) {
      const Eigen::Vector2d d = l[1] - l[0];
      const double length = d.norm();
      if (!(length > 0) || std::abs(u.dot(d / length)) < cos_parallel) return false;
      const Eigen::Vector2d n(-d.y() / length, d.x() / length);
      if (std::abs(n.dot(a - l[0])) > 0.25 * g.offset_m || std::abs(n.dot(b - l[0])) > 0.25 * g.offset_m)
        return false;
      const double s0 = u.dot(l[0] - a), s1 = u.dot(l[1] - a);
      return std::max(s0, s1) > 0.0 && std::min(s0, s1) < (b - a).norm();
    });
    if (beside) continue;
    kept.push_back(g);
    taken.push_back({a, b});
  }
  return kept;
}

}  // namespace relrad
