// Contact lines and the constrained Delaunay meshing that follows them (see contact_mesh.hpp).
// The only translation unit instantiating CGAL's 2D mesher.
#include "mesh/contact_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <Eigen/Geometry>

#include "mesh/geometric_range.hpp"
#include "mesh/mesh_cleanup.hpp"
#include "mesh/plane_frame.hpp"
#include "mesh/slot_grading.hpp"

namespace relrad {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Tds = CGAL::Triangulation_data_structure_2<CGAL::Triangulation_vertex_base_2<Kernel>,
                                                 CGAL::Delaunay_mesh_face_base_2<Kernel>>;
// Exact_predicates_tag: constraints may cross or overlap (a wall's foot along the boundary).
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;

/// Surfaces with more triangles than this are not contact-meshed: each mesh face is checked
/// against every input triangle (holes must stay holes).
constexpr int max_input_triangles = 64;

/// True when segment (p, q) (2D) lies along a boundary edge of mesh, within tolerance_m.
bool on_boundary(const TriMesh& mesh, const PlaneFrame& plane, const Eigen::Vector2d& p,
                 const Eigen::Vector2d& q, double tolerance_m) {
  for (TriMesh::HalfedgeHandle h : mesh.halfedges()) {
    if (!mesh.is_boundary(h)) continue;
    const Eigen::Vector2d a = plane.to_2d(vertex_point(mesh, mesh.from_vertex_handle(h)));
    const Eigen::Vector2d b = plane.to_2d(vertex_point(mesh, mesh.to_vertex_handle(h)));
    const Eigen::Vector2d d = b - a;
    const double length = d.norm();
    if (length == 0.0) continue;
    auto off_line = [&](const Eigen::Vector2d& x) { return std::abs(d.x() * (x - a).y() - d.y() * (x - a).x()) / length; };
    const double mid = ((p + q) / 2 - a).dot(d) / (length * length);
    if (off_line(p) <= tolerance_m && off_line(q) <= tolerance_m && mid >= 0.0 && mid <= 1.0) return true;
  }
  return false;
}

/// Overlay faces of other: parallel to the plane (within 1 degree), every vertex more than
/// tolerance_m and at most gap_m off it (a lamp panel 0.1 mm below the ceiling, a sheet pinned
/// 1 mm before a board, a sill's end 1 mm from a reveal). They hide the part of the plane under
/// them. Face by face, so that a surface with sheets elsewhere too (papers on a desk as well as
/// on the board) still hides what it covers.
std::vector<unsigned char> overlay_faces(const PlaneFrame& plane, const TriMesh& other,
                                         double tolerance_m, double gap_m) {
  std::vector<unsigned char> over(other.n_faces(), 0);
  if (!(gap_m > tolerance_m)) return over;
  const double cos_parallel = std::cos(std::numbers::pi / 180.0);
  for (TriMesh::FaceHandle f : other.faces()) {
    const auto [a, b, c] = face_points(other, f);
    bool near = true;
    for (const Eigen::Vector3d& x : {a, b, c}) {
      const double h = std::abs(plane.height(x));
      near = near && h > tolerance_m && h <= gap_m;
    }
    over[f.idx()] = near && std::abs((b - a).cross(c - a).normalized().dot(plane.normal)) >= cos_parallel;
  }
  return over;
}

}  // namespace

namespace {

/// The contact segments of the planar mesh surface among the clean surfaces, skipping clean[skip]
/// (-1: none), as contact_segments describes; its grading lines into *grading unless null, the
/// plane being part of clean[own] (-1: none).
std::vector<Segment> segments_of(const TriMesh& surface, const std::vector<TriMesh>& clean,
                                 const SurfaceIndex& index, int skip, double tolerance_m,
                                 double overlay_gap_m, std::vector<GradingLine>* grading = nullptr,
                                 int own = -1) {
  // An emitter's own light is its emission, the same across it: no grading on it.
  if (own >= 0 && index.emits[own]) grading = nullptr;

  if (surface.n_faces() == 0 || surface.n_faces() > max_input_triangles) return {};
  const std::optional<PlaneFrame> plane = plane_of(surface, tolerance_m);
  if (!plane) return {};
  const auto triangles = triangles_2d(surface, *plane);
  const double cos_leave = std::cos(8.0 * std::numbers::pi / 180.0);
  // Up to the overlay gap: a box hung 1 mm under a ceiling hides the ceiling above it.
  const double near_m = std::max(tolerance_m, overlay_gap_m);
  // Every piece kept lies within near_m of the plane and tolerance_m of a triangle: a surface
  // whose box misses this one's grown by near_m holds none (most of a furnished room's).
  Eigen::AlignedBox3d reach = mesh_bounds(surface);
  reach.min().array() -= near_m;
  reach.max().array() += near_m;
  std::vector<Segment> segments;
  for (std::size_t t = 0; t < clean.size(); ++t) {
    if (static_cast<int>(t) == skip || !index.bounds[t].intersects(reach)) continue;
    const TriMesh& other = clean[t];
    const std::vector<unsigned char> over = overlay_faces(*plane, other, tolerance_m, overlay_gap_m);
    if (grading) {
      slot_grading(surface, *plane, triangles, other, over, index, static_cast<int>(t), own, tolerance_m, *grading);
      if (grading->size() > max_grading_lines) {  // none, then
        grading->clear();
        grading = nullptr;
      }
    }
    for (TriMesh::EdgeHandle e : other.edges()) {
      TriMesh::HalfedgeHandle h = other.halfedge_handle(e, 0);
      Eigen::Vector3d p = vertex_point(other, other.from_vertex_handle(h)), q = vertex_point(other, other.to_vertex_handle(h));
      if (!(std::abs(plane->height(p)) <= near_m && std::abs(plane->height(q)) <= near_m)) continue;
      if ((p - q).norm() <= tolerance_m) continue;
      // A contact: the edge of a face that leaves the plane (a block's side standing on the
      // floor); or an overlay's outline: an edge with an overlay face on one side only.
      bool leaves = false;
      int overlay_sides = 0;
      for (TriMesh::HalfedgeHandle side : {h, other.opposite_halfedge_handle(h)}) {
        const TriMesh::FaceHandle f = other.face_handle(side);
        if (!f.is_valid()) continue;
        const auto [a, b, c] = face_points(other, f);
        const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
        if (std::abs(n.dot(plane->normal)) < cos_leave) leaves = true;
        overlay_sides += over[f.idx()];
      }
      if (!leaves && overlay_sides != 1) continue;
      if (!leaves) {  // an outline runs along the overlay's boundary halfedge (the mesher's
                      // result depends on a constraint's direction)
        const TriMesh::FaceHandle f = other.face_handle(h);
        if (f.is_valid() && over[f.idx()]) std::swap(p, q);
      }
      const Eigen::Vector2d p2 = plane->to_2d(p), q2 = plane->to_2d(q);
      for (const auto& [t0, t1] : pieces_on(p2, q2, triangles, tolerance_m)) {
        // Whole ends stay bitwise the edge's: lines that meet at a corner must meet exactly.
        const Eigen::Vector2d a2 = t0 > 0.0 ? Eigen::Vector2d(p2 + t0 * (q2 - p2)) : p2;
        const Eigen::Vector2d b2 = t1 < 1.0 ? Eigen::Vector2d(p2 + t1 * (q2 - p2)) : q2;
        if (on_boundary(surface, *plane, a2, b2, tolerance_m)) continue;
        segments.push_back({plane->to_3d(a2.x(), a2.y()), plane->to_3d(b2.x(), b2.y())});
      }
    }
  }
  return segments;
}

/// Constraints and Steiner points without CGAL's refinement: each line cut into pieces of at
/// most target_m, then the points of a square grid of spacing target_m that lie inside the
/// triangles and at least target_m / 3 from every line. CGAL's mesher keeps its angle bound by
/// splitting every constraint that a nearby point encroaches: around the 1 mm gaps and 2 cm
/// legs of a furnished room that grading made 5-10x the triangles. Here triangles next to a
/// contact may be thin, and their number is about twice area / target^2 plus the lines' pieces.
/// false (nothing inserted) when the pieces or the grid cells visited would exceed 4 max_points.
bool insert_ungraded(Cdt& cdt, const PlaneFrame& plane, const std::vector<Segment>& lines,
                     const Triangles2d& triangles, double target_m,
                     long max_points) {
  std::vector<Segment2d> whole;
  Eigen::AlignedBox2d box;
  for (const Segment& s : lines) {
    whole.push_back({plane.to_2d(s[0]), plane.to_2d(s[1])});
    box.extend(whole.back()[0]);
    box.extend(whole.back()[1]);
  }
  if (box.isEmpty()) return false;
  // A cut point within 1% of target_m of another line would make an edge as short as that
  // distance where the lines' crossing lands next to it: it is left out.
  std::vector<Segment2d> pieces;
  for (std::size_t i = 0; i < whole.size(); ++i) {
    const auto [a, b] = whole[i];
    const double count = std::ceil((b - a).norm() / target_m);
    if (!(count <= 4.0 * max_points)) return false;
    const int n = std::max(1, static_cast<int>(count));
    Eigen::Vector2d from = a;
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector2d to = k == n ? b : Eigen::Vector2d(a + (b - a) * (double(k) / n));
      if (k < n && std::any_of(whole.begin(), whole.end(), [&](const auto& other) {
            return &other != &whole[i] && distance_to_segment(to, other) < 0.01 * target_m;
          }))
        continue;
      pieces.push_back({from, to});
      from = to;
    }
    if (static_cast<double>(pieces.size()) > 4.0 * max_points) return false;
  }
  const Eigen::Vector2d extent = box.sizes();
  if (!(extent.maxCoeff() / target_m <= 4.0 * max_points)) return false;
  const long nx = static_cast<long>(extent.x() / target_m), ny = static_cast<long>(extent.y() / target_m);
  // Centred in the box, so a square gets a symmetric grid.
  const Eigen::Vector2d start = box.min() + 0.5 * (extent - target_m * Eigen::Vector2d(nx, ny));
  // Only the grid cells over each triangle's bounds are visited: a plane holding two small
  // faces far apart would otherwise walk its whole bounding box. The caller bounds the faces
  // by area; the cells visited are bounded by the triangles' boxes, at most 4x the faces.
  std::vector<std::pair<long, long>> cells;
  for (const auto& t : triangles) {
    Eigen::AlignedBox2d b;
    for (const Eigen::Vector2d& p : t) b.extend(p);
    const long i0 = std::max(0L, static_cast<long>(std::floor((b.min().x() - start.x()) / target_m)));
    const long j0 = std::max(0L, static_cast<long>(std::floor((b.min().y() - start.y()) / target_m)));
    const long i1 = std::min(nx, static_cast<long>(std::ceil((b.max().x() - start.x()) / target_m)));
    const long j1 = std::min(ny, static_cast<long>(std::ceil((b.max().y() - start.y()) / target_m)));
    if (i1 >= i0 && j1 >= j0 && static_cast<double>(i1 - i0 + 1) * (j1 - j0 + 1) > 4.0 * max_points)
      return false;  // a sliver across the plane
    for (long i = i0; i <= i1; ++i)
      for (long j = j0; j <= j1; ++j) cells.emplace_back(i, j);
    if (static_cast<double>(cells.size()) > 4.0 * max_points) return false;
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  std::vector<Kernel::Point_2> points;
  for (const auto& [i, j] : cells) {
    const Eigen::Vector2d x = start + target_m * Eigen::Vector2d(i, j);
    if (std::none_of(triangles.begin(), triangles.end(),
                     [&](const auto& t) { return distance_to_triangle(x, t) == 0.0; }))
      continue;
    if (std::any_of(pieces.begin(), pieces.end(), [&](const auto& s) { return distance_to_segment(x, s) < target_m / 3; }))
      continue;
    points.emplace_back(x.x(), x.y());
  }
  for (const auto& [p, q] : pieces)
    cdt.insert_constraint(Kernel::Point_2(p.x(), p.y()), Kernel::Point_2(q.x(), q.y()));
  cdt.insert(points.begin(), points.end());
  return true;
}

/// CGAL's Delaunay refinement of cdt (shape bound 0.125, edges up to target_edge_m), one point
/// at a time as CGAL's own loop inserts them, given up (false) once the triangulation holds 2
/// max_faces more faces than before. Where close lines make the mesher grade far beyond the
/// caller's budget (the classroom's window wall, 1 mm frames: 90k faces for a budget of 1-2k,
/// 0.15 s each) the caller's cheaper mesh follows without that cost. The 2x leaves room for
/// the faces the caller drops (holes of the input, outside the domain) before its max_faces
/// check: in the bundled scenes at 3k-120k patches, every refinement given up would have
/// failed that check.
bool refine_graded(Cdt& cdt, double target_edge_m, long max_faces) {
  CGAL::Delaunay_mesher_2<Cdt, Criteria> mesher(cdt, Criteria(0.125, target_edge_m));
  mesher.init();
  // The data structure's count (infinite faces included) is O(1); the triangulation's walks
  // the hull.
  const double limit = static_cast<double>(cdt.tds().number_of_faces()) + 2.0 * static_cast<double>(max_faces);
  while (mesher.step_by_step_refine_mesh())
    if (static_cast<double>(cdt.tds().number_of_faces()) > limit) return false;
  return true;
}

/// The faces (with their vertices) of mesh listed in faces, as a mesh of their own. A vertex
/// where the faces meet only at a point gets a copy per fan (OpenMesh rejects the face).
TriMesh submesh(const TriMesh& mesh, const std::vector<TriMesh::FaceHandle>& faces) {
  TriMesh out;
  std::vector<TriMesh::VertexHandle> copy(mesh.n_vertices());
  for (TriMesh::FaceHandle f : faces) {
    std::array<TriMesh::VertexHandle, 3> v;
    int k = 0;
    for (TriMesh::VertexHandle w : mesh.fv_range(f)) {
      if (!copy[w.idx()].is_valid()) copy[w.idx()] = out.add_vertex(mesh.point(w));
      v[k++] = copy[w.idx()];
    }
    if (!out.add_face(v[0], v[1], v[2]).is_valid()) {
      k = 0;
      for (TriMesh::VertexHandle w : mesh.fv_range(f)) v[k++] = out.add_vertex(mesh.point(w));
      out.add_face(v[0], v[1], v[2]);
    }
  }
  return out;
}

}  // namespace

SurfaceIndex surface_index(const std::vector<TriMesh>& clean, std::vector<unsigned char> emits) {
  SurfaceIndex index;
  index.bounds.reserve(clean.size());
  for (const TriMesh& mesh : clean) index.bounds.push_back(mesh_bounds(mesh));
  emits.resize(clean.size(), 0);
  index.emits = std::move(emits);
  return index;
}

std::vector<Segment> contact_segments(const std::vector<TriMesh>& clean, int s, double tolerance_m,
                                      double overlay_gap_m) {
  return segments_of(clean[s], clean, surface_index(clean), s, tolerance_m, overlay_gap_m);
}

std::vector<GradingLine> grading_lines(const TriMesh& surface, const std::vector<TriMesh>& clean,
                                       const SurfaceIndex& index, int skip, double tolerance_m,
                                       double overlay_gap_m) {
  std::vector<GradingLine> grading;
  segments_of(surface, clean, index, skip, tolerance_m, overlay_gap_m, &grading, skip);
  return grading;
}

SurfaceContacts surface_contacts(const std::vector<TriMesh>& clean, const SurfaceIndex& index, int s,
                                 double tolerance_m, double overlay_gap_m) {
  SurfaceContacts contacts;
  const TriMesh& surface = clean[s];
  if (surface.n_faces() == 0) return contacts;
  if (plane_of(surface, tolerance_m)) {
    std::vector<GradingLine> grading;
    std::vector<Segment> segments = segments_of(surface, clean, index, s, tolerance_m, overlay_gap_m, &grading, s);
    if (!segments.empty() || !grading.empty())
      contacts.parts.push_back({surface, std::move(segments), std::move(grading)});
    return contacts;
  }
  // Faces grouped by plane: unit normal and offset, rounded to 1e-6 and to tolerance_m (a plane
  // split across a rounding boundary only becomes two parts, each still planar).
  std::map<std::array<long long, 4>, std::vector<TriMesh::FaceHandle>> planes;
  for (TriMesh::FaceHandle f : surface.faces()) {
    const auto [a, b, c] = face_points(surface, f);
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    if (!n.allFinite()) continue;
    planes[{std::llround(n.x() * 1e6), std::llround(n.y() * 1e6), std::llround(n.z() * 1e6),
            std::llround(n.dot(a) / tolerance_m)}]
        .push_back(f);
  }
  std::vector<bool> in_part(surface.n_faces(), false);
  for (const auto& [key, faces] : planes) {
    if (static_cast<int>(faces.size()) > max_input_triangles) continue;
    TriMesh part = submesh(surface, faces);
    std::vector<GradingLine> grading;
    std::vector<Segment> segments = segments_of(part, clean, index, -1, tolerance_m, overlay_gap_m, &grading, s);
    if (segments.empty() && grading.empty()) continue;
    for (TriMesh::FaceHandle f : faces) in_part[f.idx()] = true;
    contacts.parts.push_back({std::move(part), std::move(segments), std::move(grading)});
  }
  if (contacts.parts.empty()) return contacts;
  std::vector<TriMesh::FaceHandle> rest;
  for (TriMesh::FaceHandle f : surface.faces())
    if (!in_part[f.idx()]) rest.push_back(f);
  contacts.rest = submesh(surface, rest);
  return contacts;
}

std::optional<TriMesh> contact_mesh(const TriMesh& clean, const std::vector<Segment>& segments,
                                    double target_edge_m, long max_faces, bool graded,
                                    std::span<const GradingLine> grading) {
  if (!(target_edge_m > 0) || clean.n_faces() == 0 || clean.n_faces() > max_input_triangles)
    return std::nullopt;
  // Planarity to 1e-9 of the surface's size: the caller found the contacts with a tolerance.
  double size = 0.0;
  for (TriMesh::EdgeHandle e : clean.edges()) size = std::max(size, clean.calc_edge_length(e));
  const std::optional<PlaneFrame> plane = plane_of(clean, 1e-6 * size);
  if (!plane) return std::nullopt;
  double area = 0.0;
  const auto triangles = triangles_2d(clean, *plane);
  for (const auto& t : triangles) {
    const Eigen::Vector2d u = t[1] - t[0], v = t[2] - t[0];
    area += std::abs(u.x() * v.y() - u.y() * v.x()) / 2;
  }
  // CGAL's mesher at size bound S leaves edges of about 0.6 S: some 3 A / S^2 faces.
  if (3.0 * area / (target_edge_m * target_edge_m) > static_cast<double>(max_faces)) return std::nullopt;

  Cdt cdt;
  auto point = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d x = plane->to_2d(p);
    return Kernel::Point_2(x.x(), x.y());
  };
  std::vector<Segment> lines;  // the boundary's edges, then the contact segments
  for (TriMesh::HalfedgeHandle h : clean.halfedges())
    if (clean.is_boundary(h))
      lines.push_back({vertex_point(clean, clean.from_vertex_handle(h)),
                       vertex_point(clean, clean.to_vertex_handle(h))});
  lines.insert(lines.end(), segments.begin(), segments.end());
  std::vector<Segment2d> contacts_2d, grading_2d;
  for (const GradingLine& g : kept_grading(grading, lines, *plane, target_edge_m)) {
    lines.push_back(g.line);
    grading_2d.push_back({plane->to_2d(g.line[0]), plane->to_2d(g.line[1])});
  }
  if (!grading_2d.empty())
    for (const Segment& c : segments) contacts_2d.push_back({plane->to_2d(c[0]), plane->to_2d(c[1])});
  // An edge from a to b lies along one of the 2D lines (both ends within 1e-9 of the size).
  auto along = [&](const std::vector<Segment2d>& on, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return std::any_of(on.begin(), on.end(), [&](const Segment2d& l) {
      return distance_to_segment(a, l) <= 1e-9 * size && distance_to_segment(b, l) <= 1e-9 * size;
    });
  };
  if (graded) {
    for (const Segment& s : lines) cdt.insert_constraint(point(s[0]), point(s[1]));
    if (!refine_graded(cdt, target_edge_m, max_faces)) return std::nullopt;
  } else {
    if (!insert_ungraded(cdt, *plane, lines, triangles, target_edge_m, max_faces)) return std::nullopt;
  }

  TriMesh mesh;
  std::map<Cdt::Vertex_handle, TriMesh::VertexHandle> vertex_of;
  std::set<std::pair<int, int>> constrained;  // constrained CDT edges, as mesh vertex indices
  auto vertex = [&](Cdt::Vertex_handle v) {
    auto [it, added] = vertex_of.try_emplace(v);
    if (added) {
      const Eigen::Vector3d p = plane->to_3d(v->point().x(), v->point().y());
      it->second = mesh.add_vertex({p.x(), p.y(), p.z()});
    }
    return it->second;
  };
  for (Cdt::Face_handle f : cdt.finite_face_handles()) {
    if (graded && !f->is_in_domain()) continue;
    const Kernel::Point_2 c = CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
    const Eigen::Vector2d centre(c.x(), c.y());
    // Holes of the input (enclosed by its boundary, so "in domain" for CGAL) stay holes.
    if (std::none_of(triangles.begin(), triangles.end(),
                     [&](const auto& t) { return distance_to_triangle(centre, t) <= 1e-9 * size; }))
      continue;
    // Lines crossing next to a third line's end can leave three nearly collinear vertices: a
    // triangle of no area (1e-12 of the surface's size squared), which covers nothing.
    if (!(std::abs(CGAL::area(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point())) >
          1e-12 * size * size))
      continue;
    // CGAL's faces are counter-clockwise in (e1, e2), i.e. about the normal: clean's orientation.
    if (!mesh.add_face(vertex(f->vertex(0)), vertex(f->vertex(1)), vertex(f->vertex(2))).is_valid())
      return std::nullopt;
    if (static_cast<long>(mesh.n_faces()) > max_faces) return std::nullopt;
    for (int i = 0; i < 3; ++i) {
      if (!f->is_constrained(i)) continue;
      const Cdt::Vertex_handle u = f->vertex(Cdt::cw(i)), w = f->vertex(Cdt::ccw(i));
      const Eigen::Vector2d a(u->point().x(), u->point().y()), b(w->point().x(), w->point().y());
      if (!grading_2d.empty() && along(grading_2d, a, b) && !along(contacts_2d, a, b)) continue;
      constrained.insert(std::minmax(vertex(u).idx(), vertex(w).idx()));
    }
  }
  // Interior constrained edges are contact lines: split the vertices along them, so that the
  // vertex values (what view interpolates) do not blur the dark under a block into the lit
  // floor beside it. The boundary's constraints are border edges, never cut; grading lines are
  // not discontinuities.
  return split_vertices_along(mesh, [&](TriMesh::EdgeHandle e) {
    const TriMesh::HalfedgeHandle h = mesh.halfedge_handle(e, 0);
    return constrained.count(std::minmax(mesh.from_vertex_handle(h).idx(),
                                         mesh.to_vertex_handle(h).idx())) > 0;
  });
}

}  // namespace relrad
