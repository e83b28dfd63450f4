// The apparent mesh (view/apparent_mesh.hpp): vertex placement, subdivision, colours.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>

#include "mesh/primitives.hpp"
#include "tests/radiosity/solver_scenes.hpp"
#include "tests/support/apparent_edges.hpp"
#include "view/aberration.hpp"
#include "view/apparent_mesh.hpp"
#include "view/observer_fields.hpp"

namespace relrad {
namespace {

const Solution& box_solution() {
  static const Solution solution = [] {
    Scene scene = test::cornell_scene(0.25, 8);
    scene.grid = WavelengthGrid(100.0, 4000.0, 24);  // serves D in [0.23, 3.6]: beta <= 0.9
    SolverOptions options;
    options.threads = 1;
    return solve_radiosity(std::move(scene), options);
  }();
  return solution;
}

CameraSpec observer(const Eigen::Vector3d& beta) {
  CameraSpec spec;
  spec.position_m = Eigen::Vector3d(0.35, 0.4, -0.6);
  spec.time_s = 1e-8;
  spec.beta = beta;
  spec.forward = Eigen::Vector3d(0.1, 0.0, 1.0);
  return spec;
}

/// Back from camera axes (x right, y up, z = -forward) to the boost axes of S'.
Eigen::Vector3d boost_axes(const Camera& camera, const Eigen::Vector3d& p) {
  return p.x() * camera.right() + p.y() * camera.up() - p.z() * camera.forward();
}

TEST(ApparentMesh, VerticesLieAlongTheAberratedDirectionAtDistanceROverD) {
  const SceneView view(box_solution());
  const Camera camera(observer(Eigen::Vector3d(0.3, -0.2, 0.8)));
  const Shader shader(view, camera.aberration().speed(), {});
  const ApparentMesh mesh = build_apparent_mesh(view, shader, camera.frame(), &camera);
  const Aberration& ab = camera.aberration();
  ASSERT_GT(mesh.positions.size(), static_cast<size_t>(view.mesh().vertex_count()));
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Vector3d offset = mesh.scene_position_m[v] - camera.spec().position_m;
    const Eigen::Vector3d d = offset.normalized();
    const Eigen::Vector3d x = boost_axes(camera, mesh.positions[v]);
    // 1e-12: the event boost and the photon-momentum formula agree to rounding.
    EXPECT_LT((x.normalized() - ab.view_to_observer(d)).norm(), 1e-12) << v;
    const double doppler = ab.doppler_from_scene(-d);
    EXPECT_NEAR(x.norm(), offset.norm() / doppler, 1e-12 * offset.norm()) << v;
    EXPECT_NEAR(mesh.doppler[v], doppler, 1e-15);
  }
}

TEST(ApparentMesh, AtRestItIsTheSceneSeenFromTheObserverInCameraAxes) {
  const SceneView view(box_solution());
  const Camera camera(observer(Eigen::Vector3d::Zero()));
  const Shader shader(view, 0.0, {});
  const ApparentMesh mesh = build_apparent_mesh(view, shader, camera.frame(), &camera);
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Vector3d offset = mesh.scene_position_m[v] - camera.spec().position_m;
    EXPECT_LT((boost_axes(camera, mesh.positions[v]) - offset).norm(), 1e-14);
  }
  // The colour at a patch corner is the solution's vertex value, shaded at D = 1.
  const auto corner = view.mesh().triangle(0);
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if ((mesh.scene_position_m[v] - view.mesh().point(corner[0])).norm() > 0.0 ||
        mesh.vertex_patch[v] != 0)
      continue;
    const Eigen::Vector3d d = (mesh.scene_position_m[v] - camera.spec().position_m).normalized();
    EXPECT_EQ(mesh.xyz[v], shader.shade(Hit{0, 1.0f, 0.0f, 0.0f}, d, 1.0).xyz);
  }
}

TEST(ApparentMesh, StraightEdgesCurveOnlyWhenMoving) {
  const SceneView view(box_solution());
  for (double speed : {0.0, 0.9}) {
    const Camera camera(observer(Eigen::Vector3d(0.0, 0.0, speed)));
    const Shader shader(view, speed, {});
    ApparentMeshOptions options;
    options.max_edge_angle_deg = 0.01;  // the longest edges bend by 0.06 degrees at 0.9c
    options.max_level = 3;
    const ApparentMesh mesh = build_apparent_mesh(view, shader, camera.frame(), &camera, options);
    // Every vertex on the first edge a-b of each patch against the chord between the apparent
    // ends: on it at rest (the map is then a translation and rotation), off it when moving.
    double largest_bend = 0.0;
    for (int face = 0; face < view.mesh().face_count(); ++face) {
      const auto t = view.mesh().triangle(face);
      const Eigen::Vector3d a = view.mesh().point(t[0]), b = view.mesh().point(t[1]);
      std::optional<Eigen::Vector3d> pa, pb;
      std::vector<Eigen::Vector3d> inner;
      for (size_t v = 0; v < mesh.positions.size(); ++v) {
        const Eigen::Vector3d s = mesh.scene_position_m[v];
        const double along = (s - a).dot(b - a) / (b - a).squaredNorm();
        // 1e-12 m: sub-vertices are formed as exact barycentric mixes, up to rounding.
        if (along < 0.0 || along > 1.0 || ((a + along * (b - a)) - s).norm() > 1e-12) continue;
        if ((s - a).norm() < 1e-12)
          pa = mesh.positions[v];
        else if ((s - b).norm() < 1e-12)
          pb = mesh.positions[v];
        else
          inner.push_back(mesh.positions[v]);
      }
      ASSERT_TRUE(pa && pb);
      const Eigen::Vector3d u = (*pb - *pa).normalized();
      for (const auto& p : inner)
        largest_bend =
            std::max(largest_bend, ((p - *pa) - (p - *pa).dot(u) * u).norm() / (*pb - *pa).norm());
    }
    if (speed == 0.0) EXPECT_LT(largest_bend, 1e-12);
    // At 0.9c edges across the view bend by ~1e-3 of their length (sagitta of a ~10 degree arc).
    else
      EXPECT_GT(largest_bend, 1e-4);
  }
}

/// A closed single-material sphere of radius 1 m seen from its centre at 0.5c.
struct SphereView {
  Solution solution = [] {
    Scene scene = test::make_scene(
        {test::surface(make_sphere(Eigen::Vector3d::Zero(), 1.0, 0.5, true), 0, 0.0)},
        {test::material(0.5, 1.0)}, 4);
    scene.grid = WavelengthGrid(100.0, 4000.0, 8);
    SolverOptions so;
    so.threads = 1;
    return solve_radiosity(std::move(scene), so);
  }();
  SceneView view{solution};
  Camera camera{[] {
    CameraSpec spec;
    spec.beta = Eigen::Vector3d(0.0, 0.0, 0.5);
    return spec;
  }()};
  Shader shader{view, 0.5, {}};
};

TEST(ApparentMesh, SharedSubVerticesMakeAWatertightMesh) {
  // 0.5 m edges on a 1 m sphere seen from its centre at 0.5c bend by degrees: at a bend of
  // 1e-4 degrees every edge that bends at all wants the cap, level 2, and shares its points
  // with the patches beside it, so every edge must have exactly two triangles.
  const SphereView s;
  ApparentMeshOptions options;
  options.max_edge_angle_deg = 1e-4;
  options.max_level = 2;
  const ApparentMesh mesh =
      build_apparent_mesh(s.view, s.shader, s.camera.frame(), nullptr, options);
  EXPECT_GT(mesh.triangles.size(), 8u * s.view.mesh().face_count());
  for (int level : mesh.triangle_level) ASSERT_LE(level, 2);
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e)
      ++edges[{std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3])}];
  for (const auto& [edge, count] : edges) EXPECT_EQ(count, 2);
  // Euler characteristic of a sphere: V - E + F = 2.
  EXPECT_EQ(static_cast<long>(mesh.positions.size()) - static_cast<long>(edges.size()) +
                static_cast<long>(mesh.triangles.size()),
            2);
}

/// Number of triangles on each undirected edge.
std::map<std::pair<int, int>, int> edge_uses(const ApparentMesh& mesh) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e)
      ++edges[{std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3])}];
  return edges;
}

TEST(ApparentMesh, MixedLevelsStayWatertight) {
  // At a 0.2 degree bend, patches whose edges bend little (forward, seen smaller at 0.5c) get
  // lower levels than others, so neighbours differ: without conforming fans the finer side's
  // edge points are T-junctions, edges used once, and cracks once the edges curve.
  const SphereView s;
  ApparentMeshOptions options;
  options.max_edge_angle_deg = 0.2;
  const ApparentMesh mesh =
      build_apparent_mesh(s.view, s.shader, s.camera.frame(), nullptr, options);
  const std::set<int> levels(mesh.triangle_level.begin(), mesh.triangle_level.end());
  ASSERT_GT(levels.size(), 1u);
  const auto edges = edge_uses(mesh);
  for (const auto& [edge, count] : edges) ASSERT_EQ(count, 2) << edge.first << "-" << edge.second;
  EXPECT_EQ(static_cast<long>(mesh.positions.size()) - static_cast<long>(edges.size()) +
                static_cast<long>(mesh.triangles.size()),
            2);
  // Every triangle keeps the orientation of its patch, with an area well above rounding.
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d& a = mesh.scene_position_m[t[0]];
    const Eigen::Vector3d n =
        (mesh.scene_position_m[t[1]] - a).cross(mesh.scene_position_m[t[2]] - a);
    // 1e-9 m^2: far above rounding of 1 m coordinates, far below the smallest piece
    // (a 0.5 m patch split 2^6 a side has pieces of ~3e-5 m^2).
    EXPECT_GT(n.dot(s.view.mesh().normal(mesh.triangle_patch[i])), 1e-9) << i;
  }
}

TEST(ApparentMesh, PatchEdgesBendByAtMostTheAngle) {
  const SceneView view(box_solution());
  const Camera camera(observer(Eigen::Vector3d(0.0, 0.0, 0.9)));
  const Shader shader(view, 0.9, {});
  // At 0.9c the box's 0.25 m patch edges bend by up to 0.063 degrees as seen.
  for (double limit_deg : {0.01, 0.002}) {
    ApparentMeshOptions options;
    options.max_edge_angle_deg = limit_deg;
    const ApparentMesh mesh = build_apparent_mesh(view, shader, camera.frame(), &camera, options);
    const double limit = limit_deg * std::numbers::pi / 180.0;
    // At the patch edges' full length the apparent lines bend by more: the test has work to do.
    double unsplit = 0.0;
    for (int f = 0; f < view.mesh().face_count(); ++f) {
      const auto t = view.mesh().triangle(f);
      unsplit = std::max(unsplit, apparent_bend(camera.frame(), view.mesh().point(t[0]),
                                                view.mesh().point(t[1])));
    }
    ASSERT_GT(unsplit, 4.0 * limit);
    // The builder checks each piece at 1/4, 1/2 and 3/4 of it; 15 points find the bend between
    // those. A piece's bend is near a parabola in its length, peaking near the middle, so the
    // peak between samples exceeds the sampled largest by well under 10%.
    const double bend = test::largest_patch_edge_bend(mesh, view.mesh(), camera.frame());
    EXPECT_LT(bend, 1.1 * limit) << limit_deg << " deg";
    EXPECT_GT(bend, 0.1 * limit) << limit_deg << " deg: split far more than needed";
  }
}

TEST(ApparentMesh, AnEdgeIsSplitFinelyOnlyWhereItCurves) {
  // A patch edge that runs from beside the observer into the distance curves strongly near the
  // observer and hardly far away: its pieces must be short there and long here. A split into
  // 2^L equal pieces (what relrad did before) would make every piece of an edge equally long.
  const SceneView view(box_solution());
  const Camera camera(observer(Eigen::Vector3d(0.0, 0.0, 0.9)));
  const Shader shader(view, 0.9, {});
  ApparentMeshOptions options;
  options.max_edge_angle_deg = 0.002;
  const ApparentMesh mesh = build_apparent_mesh(view, shader, camera.frame(), &camera, options);
  // Pieces (scene length, m) of each patch edge, keyed by its corner vertex ids.
  std::map<std::pair<int, int>, std::vector<double>> pieces;
  test::for_each_patch_edge_piece(
      mesh, view.mesh(), [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q, int lo, int hi) {
        pieces[{lo, hi}].push_back((q - p).norm());
      });
  double widest_ratio = 0.0;
  for (const auto& [edge, lengths] : pieces) {
    const auto [lo, hi] = std::minmax_element(lengths.begin(), lengths.end());
    widest_ratio = std::max(widest_ratio, *hi / *lo);
  }
  // Pieces are halves of halves, so an unequal split has a ratio of 2 or more; an equal split
  // has 1, up to rounding.
  EXPECT_GE(widest_ratio, 2.0 - 1e-9);
}

TEST(ApparentMesh, OnlyPatchesWhoseEdgesBendAreSplit) {
  const SceneView view(box_solution());
  const int patches = view.mesh().face_count();
  // At rest straight edges are seen straight: the mesh is the patch mesh, nothing split.
  {
    const Camera camera(observer(Eigen::Vector3d::Zero()));
    const Shader shader(view, 0.0, {});
    const ApparentMesh mesh = build_apparent_mesh(view, shader, camera.frame(), &camera);
    EXPECT_EQ(static_cast<int>(mesh.triangles.size()), patches);
  }
  // Moving, the split follows the bend: some patches stay whole, some are split.
  const Camera camera(observer(Eigen::Vector3d(0.0, 0.0, 0.9)));
  const Shader shader(view, 0.9, {});
  const ApparentMesh mesh = build_apparent_mesh(view, shader, camera.frame(), &camera);
  std::map<int, int> triangles_of_patch;
  for (int p : mesh.triangle_patch) ++triangles_of_patch[p];
  int whole = 0, split = 0;
  for (const auto& [patch, count] : triangles_of_patch) (count == 1 ? whole : split)++;
  EXPECT_GT(whole, 0);
  EXPECT_GT(split, 0);
}

}  // namespace
}  // namespace relrad
