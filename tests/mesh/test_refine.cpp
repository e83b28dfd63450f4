// Element subdivision by newest-vertex bisection (mesh/refine.hpp): conforming, area- and
// orientation-preserving, shape-bounded, and every element keeps its input patch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "mesh/patch_mesh.hpp"
#include "mesh/primitives.hpp"
#include "mesh/refine.hpp"

namespace relrad {
namespace {

PatchMesh unit_square() {
  TriMesh t;
  const auto a = t.add_vertex({0, 0, 0}), b = t.add_vertex({1, 0, 0}),
             c = t.add_vertex({1, 1, 0}), d = t.add_vertex({0, 1, 0});
  t.add_face(a, b, c);
  t.add_face(a, c, d);
  PatchMesh m;
  m.append(t, 0, "square");
  return m;
}

/// Edges used by one face only, counted over the whole mesh (vertex ids, as a hanging vertex
/// would leave them): a conforming refinement of a square has exactly its 4 sides' pieces.
double boundary_length(const PatchMesh& m) {
  std::map<std::pair<int, int>, int> uses;
  for (int f = 0; f < m.face_count(); ++f) {
    const auto t = m.triangle(f);
    for (int k = 0; k < 3; ++k)
      ++uses[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  }
  double length = 0.0;
  for (const auto& [e, n] : uses) {
    EXPECT_LE(n, 2) << "edge used by more than two faces";
    if (n == 1) length += (m.point(e.first) - m.point(e.second)).norm();
  }
  return length;
}

double smallest_angle_deg(const PatchMesh& m) {
  double least = 180.0;
  for (int f = 0; f < m.face_count(); ++f) {
    const auto t = m.triangle(f);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = m.point(t[(k + 1) % 3]) - m.point(t[k]);
      const Eigen::Vector3d v = m.point(t[(k + 2) % 3]) - m.point(t[k]);
      least = std::min(least, std::acos(u.normalized().dot(v.normalized())) * 180.0 / M_PI);
    }
  }
  return least;
}

TEST(Refine, MarkedFaceSplitsInFourAndNeighbourClosesTheEdge) {
  const PatchMesh m = unit_square();
  const std::vector<unsigned char> marks{1, 0};
  const RefinedMesh r = refine_marked(m, marks);
  // Face 0 becomes 4 of area 1/8; the shared diagonal is bisected, so face 1 must split too
  // (else the diagonal's midpoint would hang): 2 children of area 1/4, as NVB closure gives.
  int from0 = 0, from1 = 0;
  for (int f = 0; f < r.mesh.face_count(); ++f) {
    const int p = r.parent[f];
    (p == 0 ? from0 : from1) += 1;
    EXPECT_NEAR(r.mesh.area(f), p == 0 ? 0.125 : 0.25, 1e-15);
    EXPECT_EQ(r.mesh.patch(f), p);
    EXPECT_NEAR(r.mesh.normal(f).z(), 1.0, 1e-15) << "orientation lost";
  }
  EXPECT_EQ(from0, 4);
  EXPECT_EQ(from1, 2);
  EXPECT_NEAR(r.mesh.total_area(), 1.0, 1e-15);
  EXPECT_NEAR(boundary_length(r.mesh), 4.0, 1e-12) << "a hanging vertex opened an edge";
}

TEST(Refine, LevelsSplitAFaceThatManyTimesInOneCall) {
  const PatchMesh m = unit_square();
  // Face 0 twice: 16 children of area 1/32 inside it; face 1 only as the closure needs.
  const RefinedMesh r = refine_levels(m, std::vector<unsigned char>{2, 0});
  int from0 = 0;
  for (int f = 0; f < r.mesh.face_count(); ++f) {
    ASSERT_TRUE(r.parent[f] == 0 || r.parent[f] == 1);
    EXPECT_EQ(r.mesh.patch(f), r.parent[f]);
    if (r.parent[f] == 0) {
      ++from0;
      EXPECT_NEAR(r.mesh.area(f), 1.0 / 32, 1e-15);
    }
  }
  EXPECT_EQ(from0, 16);
  EXPECT_NEAR(r.mesh.total_area(), 1.0, 1e-15);
  EXPECT_NEAR(boundary_length(r.mesh), 4.0, 1e-12) << "a hanging vertex opened an edge";
  // The same as two calls of refine_marked, the second on face 0's children.
  const RefinedMesh once = refine_marked(m, std::vector<unsigned char>{1, 0});
  std::vector<unsigned char> again(once.parent.size());
  for (std::size_t k = 0; k < again.size(); ++k) again[k] = once.parent[k] == 0;
  const RefinedMesh twice = refine_marked(once.mesh, again);
  ASSERT_EQ(twice.mesh.face_count(), r.mesh.face_count());
  for (int v = 0; v < r.mesh.vertex_count(); ++v) EXPECT_EQ(r.mesh.point(v), twice.mesh.point(v));
  // One split everywhere is refine_marked itself.
  const RefinedMesh one = refine_levels(m, std::vector<unsigned char>{1, 1});
  const RefinedMesh direct = refine_marked(m, std::vector<unsigned char>{1, 1});
  EXPECT_EQ(one.parent, direct.parent);
  ASSERT_EQ(one.mesh.vertex_count(), direct.mesh.vertex_count());
  for (int v = 0; v < one.mesh.vertex_count(); ++v) EXPECT_EQ(one.mesh.point(v), direct.mesh.point(v));
}

TEST(Refine, RepeatedLocalRefinementStaysConformingAndWellShaped) {
  // A sphere refined six times near one point: the conforming closure spreads the splits, the
  // mesh stays closed (no edge used once), and newest-vertex bisection keeps every angle above
  // a bound fixed by the input (its children fall into finitely many similarity classes).
  TriMesh sphere = make_sphere(Eigen::Vector3d::Zero(), 1.0, 0.5, false);
  PatchMesh m;
  m.append(sphere, 0, "sphere");
  const double input_angle = smallest_angle_deg(m), input_area = m.total_area();
  std::vector<int> first_patch(m.face_count());
  for (int round = 0; round < 6; ++round) {
    std::vector<unsigned char> marks(m.face_count(), 0);
    for (int f = 0; f < m.face_count(); ++f)
      marks[f] = (m.centroid(f) - Eigen::Vector3d(0, 0, 1)).norm() < 0.6;
    RefinedMesh r = refine_marked(m, marks);
    ASSERT_GT(r.mesh.face_count(), m.face_count());
    for (int f = 0; f < r.mesh.face_count(); ++f) {
      ASSERT_EQ(r.mesh.patch(f), m.patch(r.parent[f]));
      ASSERT_GT(r.mesh.normal(f).dot(m.normal(r.parent[f])), 0.999);
    }
    m = std::move(r.mesh);
  }
  EXPECT_NEAR(boundary_length(m), 0.0, 1e-12);
  // Bisection of a triangle's angles: each child angle is at least half of one of the parent's
  // (the split corner's halves) or a parent angle; NVB's similarity classes keep it there.
  EXPECT_GT(smallest_angle_deg(m), 0.25 * input_angle);
  double area = 0.0;
  for (int f = 0; f < m.face_count(); ++f) area += m.area(f);
  EXPECT_NEAR(area, m.total_area(), 1e-12);
  // Children lie in their parent's plane: the area is the input's to rounding.
  EXPECT_NEAR(m.total_area(), input_area, 1e-12 * input_area);
}

}  // namespace
}  // namespace relrad
