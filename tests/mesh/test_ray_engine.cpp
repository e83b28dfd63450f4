// RayEngine against analytic shapes; batched vs single queries; ignoring source/target faces.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>

#include <tbb/parallel_for.h>

#include "mesh/patch_mesh.hpp"
#include "mesh/primitives.hpp"
#include "mesh/ray_engine.hpp"

namespace relrad {
namespace {

PatchMesh single_surface(TriMesh mesh, double target = 0.0) {
  std::vector<Surface> surfaces;
  surfaces.push_back(Surface{"s", std::move(mesh), 0, target});
  MeshingReport report;
  return build_patch_mesh(surfaces, report);
}

Eigen::Vector3f random_direction(std::mt19937& rng) {
  std::normal_distribution<float> normal;
  Eigen::Vector3f d;
  do d = Eigen::Vector3f(normal(rng), normal(rng), normal(rng));
  while (d.norm() < 1e-3f);
  return d.normalized();
}

TEST(RayEngine, IcosphereHitsWithinPolygonalError) {
  const double radius = 1.5;
  const PatchMesh mesh = single_surface(make_sphere({0, 0, 0}, radius, 0.2, true));
  // Every face is a chordal triangle with its vertices on the sphere: its plane lies at
  // sqrt(R^2 - rho^2) from the centre (rho = circumradius), so hits from the centre land in
  // [R cos_min, R]. Float vertices and rays add a few ulp of R.
  double inner = radius;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    const double a = (mesh.point(t[1]) - mesh.point(t[0])).norm();
    const double b = (mesh.point(t[2]) - mesh.point(t[1])).norm();
    const double c = (mesh.point(t[0]) - mesh.point(t[2])).norm();
    const double rho = a * b * c / (4.0 * mesh.area(f));
    inner = std::min(inner, std::sqrt(radius * radius - rho * rho));
  }
  const double float_slack = 8 * FLT_EPSILON * radius;
  const RayEngine engine(mesh);
  std::mt19937 rng(1);
  for (int i = 0; i < 2000; ++i) {
    Ray ray;
    ray.direction = random_direction(rng);
    const Hit hit = engine.closest_hit(ray);
    ASSERT_GE(hit.face, 0);
    EXPECT_GE(hit.t, inner - float_slack);
    EXPECT_LE(hit.t, radius + float_slack);
    // The ray leaves through the face it reports: its plane distance along the ray matches.
    const Eigen::Vector3d n = mesh.normal(hit.face), p = mesh.centroid(hit.face);
    const double t_plane = n.dot(p) / n.dot(ray.direction.cast<double>());
    EXPECT_NEAR(hit.t, t_plane, float_slack);
  }
}

TEST(RayEngine, BoxHitsExact) {
  const Eigen::Vector3d lo(-1, -0.5, 0), hi(2, 1, 0.75);
  const PatchMesh mesh = single_surface(make_box(lo, hi, true), 0.3);
  const RayEngine engine(mesh);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> unit(0.05, 0.95);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    Ray ray;
    ray.origin = o.cast<float>();
    ray.direction = random_direction(rng);
    // Slab exit distance, computed in double from the float ray.
    double exit = INFINITY;
    for (int k = 0; k < 3; ++k) {
      const double d = ray.direction[k], oo = ray.origin[k];
      if (d != 0) exit = std::min(exit, ((d > 0 ? hi[k] : lo[k]) - oo) / d);
    }
    const Hit hit = engine.closest_hit(ray);
    ASSERT_GE(hit.face, 0);
    // Float precision of coordinates of size ~2 m, a few operations deep.
    EXPECT_NEAR(hit.t, exit, 16 * FLT_EPSILON * 2.0);
    const Eigen::Vector3d x = (ray.origin + hit.t * ray.direction).cast<double>();
    EXPECT_NEAR(mesh.normal(hit.face).dot(x - mesh.centroid(hit.face)), 0.0, 16 * FLT_EPSILON * 2.0);
  }
}

TEST(RayEngine, BatchedEqualsSingleAndThreadSafe) {
  const PatchMesh mesh = single_surface(make_box({0, 0, 0}, {1, 1, 1}, true), 0.1);
  const RayEngine engine(mesh);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> unit(0.01f, 0.99f);
  std::uniform_int_distribution<int> face(0, mesh.face_count() - 1);
  std::vector<Ray> rays(1003);  // not a multiple of the packet width
  for (Ray& ray : rays) {
    ray.origin = Eigen::Vector3f(unit(rng), unit(rng), unit(rng));
    ray.direction = random_direction(rng);
    ray.t_far = 1.5f * unit(rng);  // some segments end inside the box
    ray.ignore0 = face(rng);
    ray.ignore1 = face(rng);
  }
  std::vector<Hit> hits(rays.size());
  std::vector<unsigned char> blocked(rays.size());
  engine.closest_hit(rays, hits);
  engine.occluded(rays, blocked);
  int occluded_count = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit single = engine.closest_hit(rays[i]);
    EXPECT_EQ(hits[i].face, single.face);
    EXPECT_NEAR(hits[i].t, single.t, 4 * FLT_EPSILON * 2.0f);  // same test, other vector width
    EXPECT_EQ(blocked[i] != 0, engine.occluded(rays[i]));
    EXPECT_EQ(blocked[i] != 0, single.face >= 0);
    occluded_count += blocked[i];
  }
  EXPECT_GT(occluded_count, 100);
  EXPECT_LT(occluded_count, 1000);
  // Concurrent const queries from TBB tasks give the same answers.
  std::vector<Hit> parallel(rays.size());
  tbb::parallel_for(std::size_t(0), rays.size(), [&](std::size_t i) { parallel[i] = engine.closest_hit(rays[i]); });
  for (std::size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(parallel[i].face, hits[i].face);
}

TEST(RayEngine, IgnoreCoplanarNeighbours) {
  // Two triangles of one rectangle (z = 0). Each segment runs between points just off the
  // centroids c0 (of face 0) and c1 (of face 1), crossing the plane once: at a quarter of the
  // way (inside face 0) or at three quarters (inside face 1). It grazes that face, as a
  // segment between coplanar patches does in floating point.
  const PatchMesh mesh = single_surface(make_rectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  ASSERT_EQ(mesh.face_count(), 2);
  const RayEngine engine(mesh);
  const Eigen::Vector3f c0 = mesh.centroid(0).cast<float>(), c1 = mesh.centroid(1).cast<float>();
  const Eigen::Vector3f z = Eigen::Vector3f::UnitZ();
  const float delta = 1e-3f;
  auto segment = [&](Eigen::Vector3f from, Eigen::Vector3f to, int ignore0, int ignore1) {
    Ray ray;
    ray.origin = from;
    ray.direction = to - from;
    ray.t_far = 1.0f;
    ray.ignore0 = ignore0;
    ray.ignore1 = ignore1;
    return ray;
  };
  std::vector<Ray> rays;
  for (auto [below, above] : {std::pair{delta, 3 * delta}, std::pair{3 * delta, delta}}) {
    const Eigen::Vector3f from = c0 - below * z, to = c1 + above * z;
    const int grazed = below < above ? 0 : 1;
    rays.push_back(segment(from, to, -1, -1));                  // occluded by grazed
    rays.push_back(segment(from, to, 1 - grazed, -1));          // ignoring the other: occluded
    rays.push_back(segment(from, to, 0, 1));                    // both ignored: clear
    rays.push_back(segment(from, to, 1, 0));                    // both, other order: clear
  }
  const bool expected[] = {true, true, false, false, true, true, false, false};
  std::vector<unsigned char> blocked(rays.size());
  std::vector<Hit> hits(rays.size());
  engine.occluded(rays, blocked);
  engine.closest_hit(rays, hits);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const int grazed = i < 4 ? 0 : 1;
    EXPECT_EQ(engine.occluded(rays[i]), expected[i]) << i;
    EXPECT_EQ(blocked[i] != 0, expected[i]) << i;
    EXPECT_EQ(engine.closest_hit(rays[i]).face, expected[i] ? grazed : -1) << i;
    EXPECT_EQ(hits[i].face, expected[i] ? grazed : -1) << i;
  }
}

TEST(RayEngine, EscapeGivesMinusOne) {
  const PatchMesh mesh = single_surface(make_rectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  const RayEngine engine(mesh);
  Ray away;
  away.origin = {0.5f, 0.5f, 0.1f};
  away.direction = {0.0f, 0.0f, 1.0f};
  Ray toward = away;
  toward.direction = -away.direction;
  EXPECT_EQ(engine.closest_hit(away).face, -1);
  EXPECT_FALSE(engine.occluded(away));
  const Hit hit = engine.closest_hit(toward);
  EXPECT_GE(hit.face, 0);
  EXPECT_NEAR(hit.t, 0.1f, 4 * FLT_EPSILON);
  std::vector<Ray> rays = {away, toward};
  std::vector<Hit> hits(2);
  engine.closest_hit(rays, hits);
  EXPECT_EQ(hits[0].face, -1);
  EXPECT_EQ(hits[1].face, hit.face);
  // An empty mesh is a valid scene where everything escapes.
  const RayEngine empty{PatchMesh{}};
  EXPECT_EQ(empty.closest_hit(toward).face, -1);
}

}  // namespace
}  // namespace relrad
