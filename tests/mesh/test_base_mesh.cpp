// The cheap base mesh: structured grids for quadrilateral surfaces (mesh/grid_mesh.hpp) and the
// constrained meshing of contact lines (mesh/contact_mesh.hpp). Tolerances: 1e-12 relative for
// areas and positions is double-precision round-off over a few hundred operations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Geometry>

#include "mesh/contact_mesh.hpp"
#include "mesh/grid_mesh.hpp"
#include "mesh/mesh_cleanup.hpp"

namespace relrad {
namespace {

using V = Eigen::Vector3d;

TriMesh::VertexHandle add(TriMesh& m, const V& p) { return m.add_vertex({p.x(), p.y(), p.z()}); }

/// Quad a, b, c, d (counter-clockwise about the normal) as two triangles along a-c.
void add_quad(TriMesh& m, const V& a, const V& b, const V& c, const V& d) {
  const auto va = add(m, a), vb = add(m, b), vc = add(m, c), vd = add(m, d);
  m.add_face(va, vb, vc);
  m.add_face(va, vc, vd);
}

TriMesh welded(const TriMesh& m) {
  MeshingReport report;
  return clean_surface(m, "test", report);
}

/// Length of the edges used by one face only; EXPECTs no edge used by three or more.
double boundary_length(const TriMesh& m) {
  std::map<std::pair<int, int>, int> uses;
  for (TriMesh::FaceHandle f : m.faces()) {
    std::vector<int> v;
    for (TriMesh::VertexHandle h : m.fv_range(f)) v.push_back(h.idx());
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(v[k], v[(k + 1) % 3])];
  }
  double length = 0.0;
  for (const auto& [e, n] : uses) {
    EXPECT_LE(n, 2);
    if (n == 1) length += (m.point(TriMesh::VertexHandle(e.first)) - m.point(TriMesh::VertexHandle(e.second))).norm();
  }
  return length;
}

V normal_of(const TriMesh& m, TriMesh::FaceHandle f) {
  const auto [a, b, c] = face_points(m, f);
  return (b - a).cross(c - a).normalized();
}

TEST(GridMesh, RectangleBecomesSquareCellsWithItsAreaAndOrientation) {
  TriMesh quad;
  add_quad(quad, {0, 0, 0}, {1, 0, 0}, {1, 0.5, 0}, {0, 0.5, 0});
  const auto grid = grid_mesh(quad, 0.1, 1000000);
  ASSERT_TRUE(grid);
  EXPECT_EQ(grid->n_faces(), 2u * 10 * 5);
  EXPECT_EQ(grid_face_count(quad, 0.1), 100);
  EXPECT_NEAR(mesh_area(*grid), 0.5, 1e-12);
  EXPECT_NEAR(boundary_length(*grid), 3.0, 1e-12);
  for (TriMesh::FaceHandle f : grid->faces()) EXPECT_GT(normal_of(*grid, f).z(), 1.0 - 1e-12);
  for (TriMesh::EdgeHandle e : grid->edges())
    EXPECT_LE(grid->calc_edge_length(e), 0.1 * std::sqrt(2.0) * (1 + 1e-12));
  EXPECT_FALSE(grid_mesh(quad, 0.1, 99)) << "over the face cap";
}

TEST(GridMesh, QuadsSharingASideStayConforming) {
  // An L of three unit squares: the shared sides link the divisions of all three.
  TriMesh l;
  add_quad(l, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  add_quad(l, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0});
  add_quad(l, {0, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0});
  const auto grid = grid_mesh(welded(l), 0.3, 1000000);
  ASSERT_TRUE(grid);
  EXPECT_NEAR(mesh_area(*grid), 3.0, 1e-12);
  // A hanging vertex would leave the split side's pieces as boundary edges: only the outline.
  EXPECT_NEAR(boundary_length(*grid), 8.0, 1e-12);
}

TEST(GridMesh, BentQuadKeepsItsTwoTriangles) {
  // 3 mm out of plane over 0.5 m, like the official Cornell box's red wall.
  const V a{0, 0, 0}, b{0.5, 0, 0.003}, c{0.5, 0.5, 0}, d{0, 0.5, 0};
  TriMesh quad;
  add_quad(quad, a, b, c, d);
  const auto grid = grid_mesh(quad, 0.05, 1000000);
  ASSERT_TRUE(grid);
  const V n1 = (b - a).cross(c - a).normalized(), n2 = (c - a).cross(d - a).normalized();
  for (TriMesh::VertexHandle v : grid->vertices()) {
    const TriMesh::Point& p = grid->point(v);
    const V x(p[0], p[1], p[2]);
    EXPECT_LT(std::min(std::abs((x - a).dot(n1)), std::abs((x - a).dot(n2))), 1e-12);
  }
  EXPECT_NEAR(mesh_area(*grid), mesh_area(quad), 1e-12);
}

TEST(GridMesh, LeavesOtherShapesToCgal) {
  TriMesh triangle;
  triangle.add_face(add(triangle, {0, 0, 0}), add(triangle, {1, 0, 0}), add(triangle, {0, 1, 0}));
  EXPECT_FALSE(grid_mesh(triangle, 0.1, 1000000));
  EXPECT_EQ(grid_face_count(triangle, 0.1), -1);
  TriMesh trapezoid;  // opposite sides 1 m and 0.3 m: cells would be 3x thinner on one side
  add_quad(trapezoid, {0, 0, 0}, {1, 0, 0}, {0.65, 1, 0}, {0.35, 1, 0});
  EXPECT_FALSE(grid_mesh(trapezoid, 0.1, 1000000));
  TriMesh folded;  // 90 degrees between the two triangles: not one quad
  add_quad(folded, {0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {0, 1, 0});
  EXPECT_FALSE(grid_mesh(folded, 0.1, 1000000));
}

/// The four sides (facing out) of a box over [x0, x1] x [0, h] x [z0, z1]: no top, no bottom.
TriMesh box_sides(double x0, double x1, double z0, double z1, double h) {
  TriMesh box;
  add_quad(box, {x0, 0, z0}, {x1, 0, z0}, {x1, h, z0}, {x0, h, z0});
  add_quad(box, {x1, 0, z0}, {x1, 0, z1}, {x1, h, z1}, {x1, h, z0});
  add_quad(box, {x1, 0, z1}, {x0, 0, z1}, {x0, h, z1}, {x1, h, z1});
  add_quad(box, {x0, 0, z1}, {x0, 0, z0}, {x0, h, z0}, {x0, h, z1});
  return box;
}

/// A 2 m floor (y = 0, facing up), an open-bottomed 0.4 m box standing on it, and a wall along
/// the floor's side (not a contact: its foot is the floor's boundary).
std::vector<TriMesh> room() {
  TriMesh floor, wall;
  add_quad(floor, {0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0});
  const double x0 = 0.6, x1 = 1.0, z0 = 0.7, z1 = 1.1, h = 0.4;
  TriMesh box = box_sides(x0, x1, z0, z1, h);
  add_quad(box, {x0, h, z0}, {x1, h, z0}, {x1, h, z1}, {x0, h, z1});
  add_quad(wall, {0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0});
  return {welded(floor), welded(box), welded(wall)};
}

TEST(ContactMesh, FindsTheFootprintOfABlockNotTheFootOfAWall) {
  const std::vector<TriMesh> surfaces = room();
  const std::vector<Segment> floor = contact_segments(surfaces, 0, 1e-6);
  ASSERT_EQ(floor.size(), 4u);
  for (const Segment& s : floor) {
    EXPECT_EQ(s[0].y(), 0.0);
    EXPECT_NEAR((s[0] - s[1]).norm(), 0.4, 1e-12);
  }
  EXPECT_TRUE(contact_segments(surfaces, 1, 1e-6).empty()) << "the box is not planar";
  EXPECT_TRUE(contact_segments(surfaces, 2, 1e-6).empty()) << "nothing stands on the wall";
  TriMesh rug;  // lying on the floor, not standing on it
  add_quad(rug, {0.2, 0, 0.2}, {0.2, 0, 0.5}, {0.5, 0, 0.5}, {0.5, 0, 0.2});
  EXPECT_TRUE(contact_segments({surfaces[0], welded(rug)}, 0, 1e-6).empty());
}

TEST(ContactMesh, FindsTheOutlineOfAPanelJustBelowTheCeiling) {
  TriMesh ceiling, panel;  // ceiling at y = 1 facing down; a lamp panel under it facing down
  add_quad(ceiling, {0, 1, 0}, {2, 1, 0}, {2, 1, 2}, {0, 1, 2});
  const auto panel_at = [](double gap) {
    TriMesh p;
    const double y = 1 - gap;
    add_quad(p, {0.8, y, 0.8}, {1.2, y, 0.8}, {1.2, y, 1.3}, {0.8, y, 1.3});
    return welded(p);
  };
  // Gap limits as all_contacts sets them for a 1 m scene: 1e-5 and 1e-3 m.
  const std::vector<Segment> outline = contact_segments({welded(ceiling), panel_at(1e-4)}, 0, 1e-5, 1e-3);
  ASSERT_EQ(outline.size(), 4u);
  double length = 0.0;
  for (const Segment& s : outline) {
    EXPECT_NEAR(s[0].y(), 1.0, 1e-12) << "projected into the ceiling's plane";
    EXPECT_NEAR(s[1].y(), 1.0, 1e-12);
    length += (s[0] - s[1]).norm();
  }
  EXPECT_NEAR(length, 1.8, 1e-12);
  EXPECT_TRUE(contact_segments({welded(ceiling), panel_at(0.05)}, 0, 1e-5, 1e-3).empty())
      << "5 cm below: a lamp that lights the ceiling around it, not an overlay";
  EXPECT_TRUE(contact_segments({welded(ceiling), panel_at(1e-4)}, 0, 1e-5).empty())
      << "no overlay gap given";
}

TEST(ContactMesh, NoElementCrossesTheFootprintAndNoVertexIsShared) {
  const std::vector<TriMesh> surfaces = room();
  const auto mesh = contact_mesh(surfaces[0], contact_segments(surfaces, 0, 1e-6), 0.1, 1000000);
  ASSERT_TRUE(mesh);
  EXPECT_NEAR(mesh_area(*mesh), 4.0, 1e-12);
  auto under = [](const V& p) { return p.x() > 0.6 && p.x() < 1.0 && p.z() > 0.7 && p.z() < 1.1; };
  std::map<int, int> side_of_vertex;  // 1 under the box, 0 outside
  double under_area = 0.0;
  for (TriMesh::FaceHandle f : mesh->faces()) {
    const auto p = face_points(*mesh, f);
    const int side = under((p[0] + p[1] + p[2]) / 3) ? 1 : 0;
    if (side) under_area += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    EXPECT_GT(normal_of(*mesh, f).y(), 1.0 - 1e-12) << "orientation kept";
    for (TriMesh::VertexHandle v : mesh->fv_range(f)) {
      const auto [it, added] = side_of_vertex.emplace(v.idx(), side);
      EXPECT_EQ(it->second, side) << "a vertex shared across the contact line";
    }
  }
  EXPECT_NEAR(under_area, 0.16, 1e-12) << "the footprint is a union of whole elements";
  for (TriMesh::EdgeHandle e : mesh->edges()) EXPECT_LE(mesh->calc_edge_length(e), 0.1 * (1 + 1e-9));
}

TEST(ContactMesh, APlaneOfASurfaceOfSeveralHasItsOwnContacts) {
  // Floor and wall as one surface (one material group of an OBJ): not planar, so
  // contact_segments finds nothing; its floor plane still has the box's footprint, and the
  // wall plane, where nothing stands, stays in rest.
  std::vector<TriMesh> surfaces = room();
  TriMesh both;
  add_quad(both, {0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0});
  add_quad(both, {0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0});
  surfaces = {welded(both), surfaces[1]};
  EXPECT_TRUE(contact_segments(surfaces, 0, 1e-6).empty());
  const SurfaceContacts contacts = surface_contacts(surfaces, surface_index(surfaces), 0, 1e-6);
  ASSERT_EQ(contacts.parts.size(), 1u);
  EXPECT_EQ(contacts.parts[0].segments.size(), 4u);
  EXPECT_NEAR(mesh_area(contacts.parts[0].mesh), 4.0, 1e-12) << "the floor";
  EXPECT_NEAR(mesh_area(contacts.rest), 2.0, 1e-12) << "the wall";
  EXPECT_TRUE(surface_contacts(surfaces, surface_index(surfaces), 1, 1e-6).parts.empty()) << "nothing stands on the box";
}

TEST(ContactMesh, ABoxHungJustBelowTheCeilingLeavesItsOutline) {
  // An open-topped housing 1 mm under the ceiling (a surface-mounted luminaire) hides the
  // ceiling above it: its top edges, projected into the ceiling, are contact lines when the
  // gap is within the overlay gap, and not otherwise.
  TriMesh ceiling, housing;
  add_quad(ceiling, {0, 1, 0}, {2, 1, 0}, {2, 1, 2}, {0, 1, 2});
  const double y0 = 0.9, y1 = 1 - 1e-3, x0 = 0.8, x1 = 1.2, z0 = 0.8, z1 = 1.3;
  add_quad(housing, {x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0});
  add_quad(housing, {x1, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x1, y1, z0});
  add_quad(housing, {x1, y0, z1}, {x0, y0, z1}, {x0, y1, z1}, {x1, y1, z1});
  add_quad(housing, {x0, y0, z1}, {x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1});
  add_quad(housing, {x0, y0, z0}, {x0, y0, z1}, {x1, y0, z1}, {x1, y0, z0});
  const std::vector<TriMesh> surfaces = {welded(ceiling), welded(housing)};
  const std::vector<Segment> outline = contact_segments(surfaces, 0, 1e-5, 2e-3);
  ASSERT_EQ(outline.size(), 4u);
  for (const Segment& s : outline) {
    EXPECT_NEAR(s[0].y(), 1.0, 1e-12) << "projected into the ceiling's plane";
    EXPECT_NEAR(s[1].y(), 1.0, 1e-12);
  }
  EXPECT_TRUE(contact_segments(surfaces, 0, 1e-5, 5e-4).empty()) << "1 mm is beyond a 0.5 mm gap";
}

TEST(ContactMesh, ASheetHidesWhatItCoversWhereverElseItsSurfaceLies) {
  // A sheet 1 mm before a board (z = 0, facing +z) and, in the same surface (one material),
  // a sheet lying on a desk 0.7 m away: the first still hides the board under it. The overlay
  // is found face by face, not only when all of its surface lies just before the board.
  TriMesh board, paper;
  add_quad(board, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  const double z = 1e-3;
  add_quad(paper, {0.2, 0.3, z}, {0.5, 0.3, z}, {0.5, 0.7, z}, {0.2, 0.7, z});
  add_quad(paper, {0.6, 0.5, 0.7}, {0.9, 0.5, 0.7}, {0.9, 0.5, 0.4}, {0.6, 0.5, 0.4});
  // Gap limits as all_contacts sets them for a 1.4 m scene: 1.4e-5 and 1.4e-3 m.
  const std::vector<Segment> outline = contact_segments({welded(board), welded(paper)}, 0, 1.4e-5, 1.4e-3);
  ASSERT_EQ(outline.size(), 4u) << "the pinned sheet's outline, not its diagonal";
  double length = 0.0;
  for (const Segment& s : outline) {
    EXPECT_NEAR(s[0].z(), 0.0, 1e-12) << "projected into the board's plane";
    length += (s[0] - s[1]).norm();
  }
  EXPECT_NEAR(length, 1.4, 1e-12);
}

TEST(ContactMesh, ALineRunningPastTheSurfaceIsKeptWhereItIsOnIt) {
  // A box standing on a 1 m floor and overhanging its edge x = 1 by 0.2 m (a sill reaching out
  // of its window niche along the reveal): its footprint's sides are cut at the edge, the side
  // beyond it is dropped, and no piece runs along the floor's boundary.
  TriMesh floor;
  add_quad(floor, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0});
  const double x0 = 0.8, z0 = 0.3, z1 = 0.6;
  const TriMesh box = box_sides(x0, 1.2, z0, z1, 0.1);
  const std::vector<Segment> lines = contact_segments({welded(floor), welded(box)}, 0, 1e-6);
  ASSERT_EQ(lines.size(), 3u);
  double length = 0.0;
  for (const Segment& s : lines) {
    length += (s[0] - s[1]).norm();
    for (const V& p : s) EXPECT_LE(p.x(), 1.0 + 1e-12) << "on the floor";
  }
  EXPECT_NEAR(length, 0.2 + 0.2 + 0.3, 1e-12);
  const auto mesh = contact_mesh(welded(floor), lines, 0.1, 1000000, false);
  ASSERT_TRUE(mesh);
  EXPECT_NEAR(mesh_area(*mesh), 1.0, 1e-12);
  double under = 0.0;  // the covered strip is a union of whole elements
  for (TriMesh::FaceHandle f : mesh->faces()) {
    const auto p = face_points(*mesh, f);
    const V c = (p[0] + p[1] + p[2]) / 3;
    if (c.x() > x0 && c.z() > z0 && c.z() < z1) under += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
  }
  EXPECT_NEAR(under, 0.2 * 0.3, 1e-12);
}

TEST(ContactMesh, UngradedMeshFollowsTheLinesWithElementsOfTheTargetSize) {
  // Without CGAL's angle refinement: the same footprint, edges no longer than the target, and
  // about 2 area / target^2 triangles rather than the graded mesh's count near small features.
  const std::vector<TriMesh> surfaces = room();
  const std::vector<Segment> lines = contact_segments(surfaces, 0, 1e-6);
  const auto mesh = contact_mesh(surfaces[0], lines, 0.1, 1000000, false);
  ASSERT_TRUE(mesh);
  EXPECT_NEAR(mesh_area(*mesh), 4.0, 1e-12);
  double under_area = 0.0;
  for (TriMesh::FaceHandle f : mesh->faces()) {
    const auto p = face_points(*mesh, f);
    const V c = (p[0] + p[1] + p[2]) / 3;
    if (c.x() > 0.6 && c.x() < 1.0 && c.z() > 0.7 && c.z() < 1.1)
      under_area += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    EXPECT_GT(normal_of(*mesh, f).y(), 1.0 - 1e-12) << "orientation kept";
  }
  EXPECT_NEAR(under_area, 0.16, 1e-12) << "the footprint is a union of whole elements";
  // A grid of 0.1 m squares has edges up to their diagonal, 0.1 sqrt 2 m.
  for (TriMesh::EdgeHandle e : mesh->edges())
    EXPECT_LE(mesh->calc_edge_length(e), 0.1 * std::sqrt(2.0) * (1 + 1e-9));
  // 4 m^2 at 0.1 m: 400 squares, 800 triangles; the lines and the grid points kept target/3
  // from them add or remove some: within 25%.
  EXPECT_GT(mesh->n_faces(), 600u);
  EXPECT_LT(mesh->n_faces(), 1000u);
}

TEST(ContactMesh, UngradedGridVisitsOnlyTheTrianglesNotTheirBoundingBox) {
  // Two 2 m floors 10 km apart in one plane (one material group): the grid over their bounding
  // box would have 1e10 points at 0.1 m. Only the cells over the triangles are visited, so this
  // is quick.
  std::vector<TriMesh> surfaces = room();
  TriMesh two;
  add_quad(two, {0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0});
  add_quad(two, {1e4, 0, 1e4}, {1e4, 0, 1e4 + 2}, {1e4 + 2, 0, 1e4 + 2}, {1e4 + 2, 0, 1e4});
  surfaces[0] = welded(two);
  const auto mesh = contact_mesh(surfaces[0], contact_segments(surfaces, 0, 1e-6), 0.1, 100000000, false);
  ASSERT_TRUE(mesh);
  EXPECT_NEAR(mesh_area(*mesh), 8.0, 1e-6);
  EXPECT_LT(mesh->n_faces(), 2000u);
  // With a face budget below a quarter of the grid's width in cells (1e5), it gives up.
  EXPECT_FALSE(contact_mesh(surfaces[0], contact_segments(surfaces, 0, 1e-6), 0.1, 10000, false));
}

TEST(ContactMesh, GradedMeshGivesUpAtItsBudgetAndIsTheSameBelowIt) {
  // Two lines 1 mm apart across a 2 m floor (a frame's rail beside a reveal): CGAL's graded
  // mesher keeps its angle bound by grading down to the 1 mm gap.
  const std::vector<TriMesh> surfaces = room();
  const std::vector<Segment> lines = {Segment{V(0.2, 0, 1.0), V(1.8, 0, 1.0)},
                                      Segment{V(0.2, 0, 1.001), V(1.8, 0, 1.001)}};
  const auto full = contact_mesh(surfaces[0], lines, 0.1, 1000000);
  ASSERT_TRUE(full);
  EXPECT_NEAR(mesh_area(*full), 4.0, 1e-12);
  const long faces = static_cast<long>(full->n_faces());
  EXPECT_GT(faces, 2000) << "graded far beyond the 800 faces of 0.1 m squares";
  // A budget below that count fails, as it did when the mesher ran to the end first; one at it
  // gives the same mesh, vertex for vertex.
  EXPECT_FALSE(contact_mesh(surfaces[0], lines, 0.1, faces / 4));
  EXPECT_FALSE(contact_mesh(surfaces[0], lines, 0.1, faces - 1));
  const auto at = contact_mesh(surfaces[0], lines, 0.1, faces);
  ASSERT_TRUE(at);
  ASSERT_EQ(at->n_vertices(), full->n_vertices());
  for (TriMesh::VertexHandle v : full->vertices()) EXPECT_EQ(at->point(v), full->point(v));
}

/// A 2 m floor, a plate 1 mm above its middle metre (a frame before a reveal) and, 5 mm beside
/// the plate's x = 0.5 edge, a strip standing on the floor: surfaces 0, 1, 2.
std::vector<TriMesh> slot_by_a_strip() {
  TriMesh floor, plate, strip;
  add_quad(floor, {0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0});
  add_quad(plate, {0.5, 0.001, 0.5}, {0.5, 0.001, 1.5}, {1.5, 0.001, 1.5}, {1.5, 0.001, 0.5});
  add_quad(strip, {0.495, 0.001, 0.5}, {0.495, 0.05, 0.5}, {0.495, 0.05, 1.5}, {0.495, 0.001, 1.5});
  return {welded(floor), welded(plate), welded(strip)};
}

TEST(ContactMesh, GradingLinesFollowTheMouthOfASlotAnEmitterLights) {
  const std::vector<TriMesh> surfaces = slot_by_a_strip();
  // The strip emits: the plate's outline on the floor is the slot's mouth; only its edge by the
  // strip is lit (the other three are 0.5 m and more away). Lines at 1 mm x 1/2 ... 32 inside.
  const auto lines = grading_lines(surfaces[0], surfaces, surface_index(surfaces, {0, 0, 1}), 0, 1e-6, 0.01);
  ASSERT_EQ(lines.size(), 7u);
  std::vector<double> offsets;
  for (const GradingLine& g : lines) {
    offsets.push_back(g.offset_m);
    for (const V& end : g.line) {
      EXPECT_NEAR(end.x(), 0.5 + g.offset_m, 1e-12) << "parallel to the mouth, offset inside";
      EXPECT_EQ(end.y(), 0.0) << "in the floor's plane";
    }
    EXPECT_NEAR(std::abs(g.line[1].z() - g.line[0].z()), 1.0, 1e-12) << "cut to the plate";
  }
  std::sort(offsets.begin(), offsets.end());
  for (std::size_t k = 0; k < offsets.size(); ++k) EXPECT_NEAR(offsets[k], 0.0005 * std::ldexp(1.0, int(k)), 1e-15);
  EXPECT_TRUE(grading_lines(surfaces[0], surfaces, surface_index(surfaces), 0, 1e-6, 0.01).empty())
      << "nothing emits";
  EXPECT_TRUE(grading_lines(surfaces[0], surfaces, surface_index(surfaces, {1, 0, 1}), 0, 1e-6, 0.01).empty())
      << "the floor emits: its light is its own";
  EXPECT_TRUE(grading_lines(surfaces[0], surfaces, surface_index(surfaces, {0, 0, 1}), 0, 1e-6, 0.0005).empty())
      << "the plate is farther off than the overlay gap";
}

TEST(ContactMesh, TheMeshFollowsGradingLinesWithoutSplittingAlongThem) {
  const std::vector<TriMesh> surfaces = slot_by_a_strip();
  const auto lines = grading_lines(surfaces[0], surfaces, surface_index(surfaces, {0, 0, 1}), 0, 1e-6, 0.01);
  const std::vector<Segment> contacts = contact_segments(surfaces, 0, 1e-6, 0.01);
  const auto mesh = contact_mesh(surfaces[0], contacts, 0.2, 1000000, false, lines);
  ASSERT_TRUE(mesh);
  EXPECT_NEAR(mesh_area(*mesh), 4.0, 1e-12);
  // No triangle crosses a line kept (offsets up to half the 0.2 m target: all seven), and a
  // vertex on one is not doubled (contact lines split theirs).
  std::map<std::array<double, 3>, int> at;
  for (TriMesh::VertexHandle v : mesh->vertices()) ++at[{mesh->point(v)[0], mesh->point(v)[1], mesh->point(v)[2]}];
  for (const GradingLine& g : lines) {
    const double x = g.line[0].x();
    // Its ends lie on the plate's outline, a contact line; the lines finer than 1% of the
    // target keep no cut point between (insert_ungraded).
    int on = 0;
    for (const auto& [p, n] : at) {
      if (!(std::abs(p[0] - x) < 1e-12 && p[2] > 0.5 - 1e-9 && p[2] < 1.5 + 1e-9)) continue;
      ++on;
      if (p[2] > 0.5 + 1e-9 && p[2] < 1.5 - 1e-9) {
        EXPECT_EQ(n, 1) << "a vertex on the grading line at x = " << x << " was split";
      }
    }
    EXPECT_GE(on, 2) << "the line at x = " << x << " has no vertices";
    for (TriMesh::FaceHandle f : mesh->faces()) {
      const auto p = face_points(*mesh, f);
      const double lo = std::min({p[0].x(), p[1].x(), p[2].x()}), hi = std::max({p[0].x(), p[1].x(), p[2].x()});
      const double z = (p[0].z() + p[1].z() + p[2].z()) / 3;
      if (z > 0.5 && z < 1.5) {
        EXPECT_FALSE(lo < x - 1e-12 && hi > x + 1e-12) << "a triangle crosses x = " << x;
      }
    }
  }
}

}  // namespace
}  // namespace relrad
