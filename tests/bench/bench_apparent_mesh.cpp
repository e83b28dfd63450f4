// Benchmark (prints figures, not a test): the apparent mesh's size and the bend of its patch
// edges, adaptive (view/apparent_mesh.hpp) against the uniform rule relrad used before (every
// patch split 2^L per edge, L = ceil(log2(widest edge angle as seen / 0.5 deg)), at most 6;
// counted here, not built), at the uniform rule's own largest bend and at the default.
// Usage: bench_apparent_mesh SOLUTION.vtp [beta=0.9] [x,y,z=0.278,0.273,-0.8]
// Observer: at x,y,z (m; default the Cornell box's official camera), flying along +z.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <unordered_map>

#include <Eigen/Geometry>

#include "io/formats/fields/fields_file.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "tests/support/apparent_edges.hpp"
#include "view/apparent_mesh.hpp"
#include "view/observer_fields.hpp"

using namespace relrad;
using relrad::test::largest_patch_edge_bend;
using relrad::test::sampled_bend;

namespace {

constexpr double degree = std::numbers::pi / 180.0;

long long edge_key(int a, int b, int count) {
  return static_cast<long long>(std::min(a, b)) * count + std::max(a, b);
}

/// The uniform rule: triangles (each face 4^L plus one per point of a finer neighbour's edge)
/// and the largest bend (radians) of the pieces of every patch edge.
void uniform_rule(const PatchMesh& mesh, const ObserverFrame& frame, long long& triangles,
                  double& bend) {
  std::vector<int> level(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    double widest = 0.0;
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d a = apparent_position(frame, mesh.point(t[e])).normalized();
      const Eigen::Vector3d b = apparent_position(frame, mesh.point(t[(e + 1) % 3])).normalized();
      widest = std::max(widest, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
    const double limit = 0.5 * degree;
    level[f] = std::min(6, widest > limit ? static_cast<int>(std::ceil(std::log2(widest / limit))) : 0);
  }
  std::unordered_map<long long, int> edge_level;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int e = 0; e < 3; ++e) {
      int& l = edge_level[edge_key(t[e], t[(e + 1) % 3], mesh.vertex_count())];
      l = std::max(l, level[f]);
    }
  }
  triangles = 0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    triangles += 1LL << (2 * level[f]);
    for (int e = 0; e < 3; ++e)
      triangles += (1LL << edge_level[edge_key(t[e], t[(e + 1) % 3], mesh.vertex_count())]) -
                   (1LL << level[f]);
  }
  bend = 0.0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int e = 0; e < 3; ++e) {
      const int n = 1 << edge_level[edge_key(t[e], t[(e + 1) % 3], mesh.vertex_count())];
      const Eigen::Vector3d a = mesh.point(t[e]), b = mesh.point(t[(e + 1) % 3]);
      for (int k = 0; k < n; ++k)
        bend = std::max(bend, sampled_bend(frame, a + (b - a) * (double(k) / n),
                                           a + (b - a) * (double(k + 1) / n)));
    }
  }
}

/// Builds and writes the adaptive mesh at bend limit_deg; prints cells, bytes and times. With
/// target_deg, the limit is lowered (at most 8 times) until the measured bend is at most it:
/// the builder samples 3 points of a piece, the measure 15, so the limit alone can overshoot.
void adaptive(const SceneView& view, const Shader& shader, const Camera& camera, double limit_deg,
              const char* label, double target_deg = 0.0) {
  ApparentMeshOptions options;
  options.max_edge_angle_deg = limit_deg;
  ApparentMesh mesh;
  double measured = 0.0, build_s = 0.0;
  for (int attempt = 0; attempt < 9; ++attempt) {
    const auto t0 = std::chrono::steady_clock::now();
    mesh = build_apparent_mesh(view, shader, camera.frame(), &camera, options);
    build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    measured = largest_patch_edge_bend(mesh, view.mesh(), camera.frame()) / degree;
    if (!(target_deg > 0.0) || measured <= target_deg) break;
    options.max_edge_angle_deg *= 0.98 * target_deg / measured;
  }
  const auto t1 = std::chrono::steady_clock::now();
  const auto file = std::filesystem::temp_directory_path() / "bench_apparent_mesh.vtp";
  write_apparent_mesh(file, mesh, camera, ToneSettings{}, FileTime{}, {});
  const auto t2 = std::chrono::steady_clock::now();
  std::printf("adaptive, %-22s limit %.4f deg, measured bend %.4f deg: %9zu cells, %9zu points, "
              "%6.2f MB; build %.2f s, write %.2f s\n",
              label, options.max_edge_angle_deg, measured, mesh.triangles.size(),
              mesh.positions.size(), std::filesystem::file_size(file) / 1e6, build_s,
              std::chrono::duration<double>(t2 - t1).count());
  std::filesystem::remove(file);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_apparent_mesh SOLUTION.vtp [beta=0.9] [x,y,z]\n");
    return 2;
  }
  const double beta = argc > 2 ? std::atof(argv[2]) : 0.9;
  const Solution solution = read_solution(argv[1]);
  const SceneView view(solution);
  CameraSpec spec;
  spec.position_m = Eigen::Vector3d(0.278, 0.273, -0.8);
  if (argc > 3 && std::sscanf(argv[3], "%lf,%lf,%lf", &spec.position_m.x(), &spec.position_m.y(),
                              &spec.position_m.z()) != 3) {
    std::fprintf(stderr, "position must be x,y,z\n");
    return 2;
  }
  spec.forward = Eigen::Vector3d::UnitZ();
  spec.vertical_fov_deg = 39.3;
  spec.beta = Eigen::Vector3d(0, 0, beta);
  const Camera camera(spec);
  const Shader shader(view, beta, {});
  std::printf("%s: %d patches, observer at (%g, %g, %g) m, %.2fc along +z\n", argv[1],
              view.mesh().face_count(), spec.position_m.x(), spec.position_m.y(),
              spec.position_m.z(), beta);
  long long uniform_triangles = 0;
  double uniform_bend = 0.0;
  uniform_rule(view.mesh(), camera.frame(), uniform_triangles, uniform_bend);
  std::printf("uniform rule (0.5 deg pieces, counted): %9lld cells; measured bend of patch edges %.4f deg\n",
              uniform_triangles, uniform_bend / degree);
  adaptive(view, shader, camera, uniform_bend / degree, "at the uniform's bend,",
           uniform_bend / degree);
  adaptive(view, shader, camera, ApparentMeshOptions{}.max_edge_angle_deg, "at the default,");
  return 0;
}
