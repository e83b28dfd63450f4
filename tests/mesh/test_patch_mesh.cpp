// build_patch_mesh: area preservation, edge lengths, materials, clean-up, crease splitting,
// patch-count targets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include <OpenMesh/Core/IO/MeshIO.hh>

#include "mesh/mesh_cleanup.hpp"
#include "mesh/patch_mesh.hpp"
#include "mesh/primitives.hpp"

namespace relrad {
namespace {

Surface surface(const std::string& name, TriMesh mesh, int material, double target) {
  return Surface{name, std::move(mesh), material, target};
}

/// Sum of patch areas per surface index, m^2.
std::vector<double> surface_areas(const PatchMesh& mesh) {
  std::vector<double> areas(mesh.surface_names().size(), 0.0);
  for (int f = 0; f < mesh.face_count(); ++f) areas[mesh.surface(f)] += mesh.area(f);
  return areas;
}

/// The Cornell box OBJ (mm) in metres, one Surface per quad (its connected components: the
/// file gives every quad its own vertices). Material = surface index.
std::vector<Surface> cornell_surfaces() {
  TriMesh all;
  const std::string path = std::string(RELRAD_SOURCE_DIR) + "/examples/cornell_box/cornell_box.obj";
  if (!OpenMesh::IO::read_mesh(all, path)) throw std::runtime_error("cannot read " + path);
  std::vector<int> component(all.n_vertices(), -1);
  int components = 0;
  for (TriMesh::VertexHandle seed : all.vertices()) {
    if (component[seed.idx()] >= 0) continue;
    std::vector<TriMesh::VertexHandle> stack = {seed};
    component[seed.idx()] = components;
    while (!stack.empty()) {
      const TriMesh::VertexHandle v = stack.back();
      stack.pop_back();
      for (TriMesh::VertexHandle w : all.vv_range(v))
        if (component[w.idx()] < 0) component[w.idx()] = components, stack.push_back(w);
    }
    ++components;
  }
  std::vector<Surface> surfaces(components);
  std::vector<std::map<int, TriMesh::VertexHandle>> local(components);
  for (int c = 0; c < components; ++c) surfaces[c] = {"quad" + std::to_string(c), {}, c, 0.0};
  for (TriMesh::FaceHandle f : all.faces()) {
    std::vector<TriMesh::VertexHandle> handles;
    int c = -1;
    for (TriMesh::VertexHandle v : all.fv_range(f)) {
      c = component[v.idx()];
      auto [it, inserted] = local[c].try_emplace(v.idx());
      if (inserted) it->second = surfaces[c].mesh.add_vertex(all.point(v) * 0.001);
      handles.push_back(it->second);
    }
    surfaces[c].mesh.add_face(handles);
  }
  return surfaces;
}

/// Largest angle between the normals of adjacent faces, rad: 0 for planar input.
double crease_angle(const TriMesh& mesh) {
  double angle = 0.0;
  for (TriMesh::EdgeHandle e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const auto p0 = face_points(mesh, mesh.face_handle(h));
    const auto p1 = face_points(mesh, mesh.opposite_face_handle(h));
    const Eigen::Vector3d n0 = (p0[1] - p0[0]).cross(p0[2] - p0[0]).normalized();
    const Eigen::Vector3d n1 = (p1[1] - p1[0]).cross(p1[2] - p1[0]).normalized();
    angle = std::max(angle, std::atan2(n0.cross(n1).norm(), n0.dot(n1)));
  }
  return angle;
}

TEST(PatchMesh, RectangleAreaPreservedAndEdgesNearTarget) {
  const double target = 0.05;
  std::vector<Surface> input;
  input.push_back(surface("rect", make_rectangle({0, 0, 0}, {1.3, 0.2, 0}, {-0.1, 0.7, 0.4}), 2, target));
  const double area = mesh_area(input[0].mesh);
  MeshingReport report;
  const PatchMesh mesh = build_patch_mesh(input, report);
  // Boundary and plane are kept exactly; only rounding in the area sums remains.
  EXPECT_NEAR(mesh.total_area(), area, 1e-9 * area);
  double sum = 0;
  for (int f = 0; f < mesh.face_count(); ++f) sum += mesh.area(f);
  EXPECT_NEAR(sum, area, 1e-9 * area);
  // CGAL splits edges above 4/3 and collapses below 4/5 of the target, so nearly every edge
  // ends in [0.5, 1.5] x target; boundary splitting and relaxation leave a few outside.
  EXPECT_GT(report.edge_within_target, 0.9);
  EXPECT_GT(report.edge_median_m, 0.8 * target);
  EXPECT_LT(report.edge_median_m, 4.0 / 3.0 * target);
  EXPECT_EQ(mesh.face_count(), static_cast<int>(mesh.mesh().n_faces()));
  for (int f = 0; f < mesh.face_count(); ++f) {
    EXPECT_EQ(mesh.material(f), 2);
    const auto t = mesh.triangle(f);
    const Eigen::Vector3d c = (mesh.point(t[0]) + mesh.point(t[1]) + mesh.point(t[2])) / 3.0;
    EXPECT_LT((c - mesh.centroid(f)).norm(), 1e-15);
  }
}

/// The same triangles, each with its own three vertices (as STL files give them).
TriMesh unshared(const TriMesh& mesh) {
  TriMesh out;
  for (TriMesh::FaceHandle f : mesh.faces()) {
    std::vector<TriMesh::VertexHandle> handles;
    for (TriMesh::VertexHandle v : mesh.fv_range(f)) handles.push_back(out.add_vertex(mesh.point(v)));
    out.add_face(handles);
  }
  return out;
}

TEST(PatchMesh, BoxVerticesSplitAlongEdges) {
  for (auto [target, share] : {std::pair{0.0, true}, {0.0, false}, {0.1, true}, {0.1, false}}) {
    const TriMesh box = make_box({0, 0, 0}, {1, 0.5, 0.7}, true);
    std::vector<Surface> input;
    input.push_back(surface("box", share ? box : unshared(box), 0, target));
    const double area = mesh_area(input[0].mesh);
    MeshingReport report;
    const PatchMesh mesh = build_patch_mesh(input, report);
    EXPECT_NEAR(mesh.total_area(), area, 1e-9 * area);
    if (target == 0.0) {
      EXPECT_EQ(mesh.vertex_count(), 24);  // 4 corners per face plane: welded, then split
    }
    // Every vertex is used only by faces of one plane.
    std::vector<int> first_face(mesh.vertex_count(), -1);
    for (int f = 0; f < mesh.face_count(); ++f)
      for (int v : mesh.triangle(f)) {
        if (first_face[v] < 0) first_face[v] = f;
        EXPECT_GT(mesh.normal(f).dot(mesh.normal(first_face[v])), 1.0 - 1e-12);
      }
    // Inward box: normals point to the centre.
    for (int f = 0; f < mesh.face_count(); ++f)
      EXPECT_LT(mesh.normal(f).dot(mesh.centroid(f) - Eigen::Vector3d(0.5, 0.25, 0.35)), 0.0);
  }
}

TEST(PatchMesh, MaterialsAndSurfacesPreserved) {
  std::vector<Surface> input;
  input.push_back(surface("floor", make_rectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 3, 0.1));
  input.push_back(surface("disk", make_disk({0.5, 0.5, 1}, {0, 0, -1}, 0.3, 0.05), 7, 0.08));
  input.push_back(surface("ball", make_sphere({2, 2, 2}, 0.5, 0.1, false), 5, 0.0));
  std::vector<double> areas;
  for (const Surface& s : input) areas.push_back(mesh_area(s.mesh));
  MeshingReport report;
  const PatchMesh mesh = build_patch_mesh(input, report);
  ASSERT_EQ(mesh.surface_names().size(), 3u);
  const std::vector<double> got = surface_areas(mesh);
  for (int s = 0; s < 3; ++s) EXPECT_NEAR(got[s], areas[s], 1e-9 * areas[s]);  // planar or kept
  const int materials[] = {3, 7, 5};
  for (int f = 0; f < mesh.face_count(); ++f) EXPECT_EQ(mesh.material(f), materials[mesh.surface(f)]);
  // Faces of one surface are contiguous, in input order: face index = patch index.
  for (int f = 1; f < mesh.face_count(); ++f) EXPECT_GE(mesh.surface(f), mesh.surface(f - 1));
  EXPECT_TRUE(report.warnings.empty());
}

TEST(PatchMesh, DegenerateAndDuplicateFacesRemoved) {
  // A unit square as two triangles with unshared vertices (as an STL gives them), plus a
  // collinear sliver, a repeated triangle and the same triangle wound the other way.
  TriMesh mesh;
  auto tri = [&](Eigen::Vector3d a, Eigen::Vector3d b, Eigen::Vector3d c) {
    mesh.add_face(mesh.add_vertex({a.x(), a.y(), a.z()}), mesh.add_vertex({b.x(), b.y(), b.z()}),
                  mesh.add_vertex({c.x(), c.y(), c.z()}));
  };
  const Eigen::Vector3d p0(0, 0, 0), p1(1, 0, 0), p2(1, 1, 0), p3(0, 1, 0);
  tri(p0, p1, p2);
  tri(p0, p2, p3);
  tri(p0, p1, 0.5 * (p0 + p1));  // zero area
  tri(p0, p1, p2);               // duplicate
  tri(p0, p3, p2);               // duplicate, reversed
  std::vector<Surface> input;
  input.push_back(surface("messy", mesh, 1, 0.0));
  MeshingReport report;
  const PatchMesh patches = build_patch_mesh(input, report);
  EXPECT_EQ(report.degenerate_removed, 1);
  EXPECT_EQ(report.duplicates_removed, 2);
  EXPECT_EQ(report.warnings.size(), 2u);
  EXPECT_EQ(patches.face_count(), 2);
  EXPECT_EQ(patches.vertex_count(), 4);  // welded: the square's corners are shared
  EXPECT_NEAR(patches.total_area(), 1.0, 1e-15);
}

TEST(PatchMesh, EdgeForPatchCountTilesArea) {
  const double edge = edge_for_patch_count(2.5, 1000);
  EXPECT_NEAR(1000 * std::sqrt(3.0) / 4 * edge * edge, 2.5, 1e-12);
  EXPECT_EQ(edge_for_patch_count(1.0, 0), 0.0);
}

TEST(PatchMesh, CornellBoxPatchCount) {
  for (int count : {1000, 10000}) {
    std::vector<Surface> input = cornell_surfaces();
    ASSERT_EQ(input.size(), 16u);
    std::vector<double> areas;
    std::vector<double> crease;
    for (const Surface& s : input) areas.push_back(mesh_area(s.mesh)), crease.push_back(crease_angle(s.mesh));
    MeshingReport report;
    const PatchMesh mesh = build_patch_mesh(input, report, MeshingOptions{count, 30.0});
    std::printf("Cornell box, %d patches wanted: %d patches, edge %.4f m (%d passes); "
                "edges min %.4f median %.4f max %.4f m, %.1f%% within [0.5, 1.5] x target\n",
                count, mesh.face_count(), report.patch_count_edge_m, report.patch_count_passes,
                report.edge_min_m, report.edge_median_m, report.edge_max_m,
                100 * report.edge_within_target);
    EXPECT_NEAR(mesh.face_count(), count, 0.05 * count);  // the promise of MeshingOptions
    const std::vector<double> got = surface_areas(mesh);
    for (std::size_t s = 0; s < input.size(); ++s) {
      if (crease[s] < 1e-12) {  // planar (to rounding)
        EXPECT_NEAR(got[s], areas[s], 1e-9 * areas[s]) << input[s].name;
      } else {
        // The red wall is 3.2 mm out of plane, a crease of phi = 0.008 rad. With the boundary
        // kept, input and output both project one-to-one onto the mean plane and tilt from it
        // by at most phi / 2, so their areas differ by at most 1 / cos(phi / 2) - 1.
        std::printf("  %s: crease %.4f rad, area change %.2e relative\n", input[s].name.c_str(),
                    crease[s], got[s] / areas[s] - 1);
        EXPECT_NEAR(got[s], areas[s], (1 / std::cos(crease[s] / 2) - 1) * areas[s]) << input[s].name;
      }
    }
    // As for the rectangle: CGAL keeps edges in [4/5, 4/3] x target away from constraints.
    EXPECT_GT(report.edge_within_target, 0.9);
  }
}

}  // namespace
}  // namespace relrad
