// Built-in shapes: areas, orientation, closedness, transforms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mesh/mesh_cleanup.hpp"
#include "mesh/primitives.hpp"

namespace relrad {
namespace {

Eigen::Vector3d to_eigen(const TriMesh::Point& p) { return {p[0], p[1], p[2]}; }

/// Signed enclosed volume (divergence theorem), m^3: positive when normals point out.
double signed_volume(const TriMesh& mesh) {
  double volume = 0.0;
  for (TriMesh::FaceHandle f : mesh.faces()) {
    const auto p = face_points(mesh, f);
    volume += p[0].dot(p[1].cross(p[2])) / 6.0;
  }
  return volume;
}

int boundary_edges(const TriMesh& mesh) {
  int count = 0;
  for (TriMesh::EdgeHandle e : mesh.edges()) count += mesh.is_boundary(e) ? 1 : 0;
  return count;
}

Eigen::Vector3d face_normal(const TriMesh& mesh, TriMesh::FaceHandle f) {
  const auto p = face_points(mesh, f);
  return (p[1] - p[0]).cross(p[2] - p[0]).normalized();
}

TEST(Primitives, RectangleAreaAndNormal) {
  const Eigen::Vector3d u(2.0, 0.0, 0.0), v(0.5, 3.0, 0.0);
  const TriMesh mesh = make_rectangle({1, 2, 3}, u, v);
  EXPECT_EQ(mesh.n_faces(), 2u);
  EXPECT_NEAR(mesh_area(mesh), u.cross(v).norm(), 1e-12);  // exact up to rounding
  for (TriMesh::FaceHandle f : mesh.faces())
    EXPECT_NEAR(face_normal(mesh, f).dot(u.cross(v).normalized()), 1.0, 1e-12);
}

TEST(Primitives, BoxOutwardAndInward) {
  const Eigen::Vector3d lo(-1, 0, 2), hi(2, 0.5, 3);
  const Eigen::Vector3d size = hi - lo;
  const double area = 2 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x());
  for (bool inward : {false, true}) {
    const TriMesh box = make_box(lo, hi, inward);
    EXPECT_EQ(box.n_faces(), 12u);
    EXPECT_EQ(boundary_edges(box), 0);
    EXPECT_NEAR(mesh_area(box), area, 1e-12);
    EXPECT_NEAR(signed_volume(box), (inward ? -1 : 1) * size.prod(), 1e-12);
    const Eigen::Vector3d center = 0.5 * (lo + hi);
    for (TriMesh::FaceHandle f : box.faces()) {
      const auto p = face_points(box, f);
      const double side = face_normal(box, f).dot((p[0] + p[1] + p[2]) / 3.0 - center);
      EXPECT_EQ(side > 0, !inward);
    }
  }
}

TEST(Primitives, SphereOnSphereClosedAndOriented) {
  const Eigen::Vector3d center(0.3, -0.2, 1.0);
  const double radius = 2.0, target = 0.2;
  for (bool inward : {false, true}) {
    const TriMesh sphere = make_sphere(center, radius, target, inward);
    EXPECT_EQ(boundary_edges(sphere), 0);
    for (TriMesh::VertexHandle v : sphere.vertices())
      EXPECT_NEAR((to_eigen(sphere.point(v)) - center).norm(), radius, 1e-12);
    for (TriMesh::FaceHandle f : sphere.faces()) {
      const auto p = face_points(sphere, f);
      const double side = face_normal(sphere, f).dot((p[0] + p[1] + p[2]) / 3.0 - center);
      EXPECT_EQ(side > 0, !inward);
    }
    // Inscribed polyhedron: less area and volume than the sphere, and close to it.
    const double area = mesh_area(sphere), sphere_area = 4 * std::numbers::pi * radius * radius;
    EXPECT_LT(area, sphere_area);
    // Level 3 (1280 faces, edges ~R/8): the inscribed faces lie within about (edge/R)^2 / 6 of
  // the sphere in relative terms, so the area is short by well under 2%.
  EXPECT_GT(area, 0.98 * sphere_area);
    EXPECT_EQ(signed_volume(sphere) > 0, !inward);
    // The level is chosen by rounding log2(level-0 edge / target), so the mean edge is within
    // a factor sqrt(2) of the target, times the icosphere's spread of edge lengths (< 1.25).
    double sum = 0;
    for (TriMesh::EdgeHandle e : sphere.edges()) sum += sphere.calc_edge_length(e);
    const double mean = sum / sphere.n_edges();
    EXPECT_GT(mean, target / std::sqrt(2.0) / 1.25);
    EXPECT_LT(mean, target * std::sqrt(2.0) * 1.25);
  }
}

TEST(Primitives, DiskPolygonArea) {
  const Eigen::Vector3d normal = Eigen::Vector3d(1, 2, 2).normalized();
  const double radius = 0.5, target = 0.05;
  const TriMesh disk = make_disk({0, 1, 0}, normal, radius, target);
  // 10 rings, outer polygon with m = 60 sides: area (m/2) R^2 sin(2 pi / m) exactly.
  const int m = 6 * static_cast<int>(std::ceil(radius / target));
  EXPECT_NEAR(mesh_area(disk), 0.5 * m * radius * radius * std::sin(2 * std::numbers::pi / m),
              1e-12);
  EXPECT_EQ(boundary_edges(disk), m);
  for (TriMesh::FaceHandle f : disk.faces()) EXPECT_NEAR(face_normal(disk, f).dot(normal), 1.0, 1e-9);
  for (TriMesh::EdgeHandle e : disk.edges()) {
    if (disk.is_boundary(e)) {
      EXPECT_LE(disk.calc_edge_length(e), std::numbers::pi / 3 * target);
    }
  }
}

TEST(Primitives, MirrorKeepsNormalsOutward) {
  TriMesh box = make_box({0, 0, 0}, {1, 2, 3}, false);
  Transform mirror = Transform::Identity();
  mirror.scale(Eigen::Vector3d(-1.0, 1.0, 1.0));
  mirror.pretranslate(Eigen::Vector3d(5, 0, 0));
  transform_mesh(box, mirror);
  EXPECT_NEAR(signed_volume(box), 6.0, 1e-12);
  EXPECT_EQ(boundary_edges(box), 0);

  TriMesh rect = make_rectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  Transform rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()));
  rotate.scale(2.0);
  transform_mesh(rect, rotate);
  EXPECT_NEAR(mesh_area(rect), 4.0, 1e-12);
  for (TriMesh::FaceHandle f : rect.faces())
    EXPECT_NEAR(face_normal(rect, f).dot(rotate.linear() * Eigen::Vector3d::UnitZ() / 2.0), 1.0,
                1e-12);
}

}  // namespace
}  // namespace relrad
