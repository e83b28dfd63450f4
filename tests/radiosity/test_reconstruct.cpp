// Vertex reconstruction (radiosity/reconstruct.hpp): what view interpolates between elements.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "radiosity/reconstruct.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using V = Eigen::Vector3d;

// A unit square in z = 0 meshed at 5 cm.
PatchMesh square_mesh() {
  std::vector<Surface> s;
  s.push_back(test::surface(make_rectangle(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)), 0, 0.05, "sq"));
  return test::make_scene(std::move(s), {test::material(0.5)}, 1).mesh;
}

// Per face, the mean of field over it (edge-midpoint rule: exact for quadratics).
Eigen::MatrixXf face_means(const PatchMesh& mesh, const std::function<double(const V&)>& field) {
  Eigen::MatrixXf out(mesh.face_count(), 1);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    const V a = mesh.point(t[0]), b = mesh.point(t[1]), c = mesh.point(t[2]);
    out(f, 0) = static_cast<float>((field((a + b) / 2) + field((b + c) / 2) + field((c + a) / 2)) / 3);
  }
  return out;
}

// Largest and root-mean-square |vertex value - field| over the vertices at least `margin` m
// inside the square.
struct VertexError {
  double worst = 0.0, rms = 0.0;
};
VertexError interior_error(const PatchMesh& mesh, const Eigen::MatrixXf& vertex,
                           const std::function<double(const V&)>& field, double margin) {
  VertexError e;
  int count = 0;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const V p = mesh.point(v);
    if (std::min({p.x(), p.y(), 1 - p.x(), 1 - p.y()}) < margin) continue;
    const double d = std::abs(vertex(v, 0) - field(p));
    e.worst = std::max(e.worst, d);
    e.rms += d * d;
    ++count;
  }
  e.rms = count > 0 ? std::sqrt(e.rms / count) : 0.0;
  return e;
}

// The face-area average alone flattens a smooth maximum by about the field's curvature times
// the squared element size; the correction step restores most of it where the field is
// curved, and at the peak itself as far as the limiter allows (a vertex stays within its
// faces' values, which all lie below the peak). A bump of 0.5 over a radius of 0.2 m on 5 cm
// elements, the vertices within 0.2 m of its top: measured RMS 0.0066 -> 0.0032, worst
// 0.0169 -> 0.0103; required: RMS at least halved, worst lowered by a fifth.
TEST(Reconstruct, ASmoothPeakIsKeptBetterThanByAveraging) {
  const PatchMesh mesh = square_mesh();
  const auto bump = [](const V& p) {
    return 1.0 + 0.5 * std::exp(-((p - V(0.5, 0.5, 0)).squaredNorm()) / (0.2 * 0.2));
  };
  const Eigen::MatrixXf means = face_means(mesh, bump);
  const Eigen::MatrixXf vertex = reconstruct_vertices(mesh, means);
  // The plain average, for comparison: every vertex the area-weighted mean of its faces.
  Eigen::MatrixXf average = Eigen::MatrixXf::Zero(mesh.vertex_count(), 1);
  Eigen::VectorXf weight = Eigen::VectorXf::Zero(mesh.vertex_count());
  for (int f = 0; f < mesh.face_count(); ++f)
    for (int v : mesh.triangle(f)) {
      average(v, 0) += static_cast<float>(mesh.area(f)) * means(f, 0);
      weight[v] += static_cast<float>(mesh.area(f));
    }
  for (int v = 0; v < mesh.vertex_count(); ++v) average(v, 0) /= weight[v];
  const VertexError plain = interior_error(mesh, average, bump, 0.3);
  const VertexError corrected = interior_error(mesh, vertex, bump, 0.3);
  std::printf("vertex error: averaged rms %.4f worst %.4f, corrected rms %.4f worst %.4f\n",
              plain.rms, plain.worst, corrected.rms, corrected.worst);
  EXPECT_GT(plain.worst, 0.01);
  EXPECT_LT(corrected.rms, 0.5 * plain.rms);
  EXPECT_LT(corrected.worst, 0.8 * plain.worst);
}

// A linear field: its exact vertex values are a fixed point of the correction, and the
// averaging is exact at interior vertices of a symmetric mesh only; interior vertices must be
// within 1e-4 of the field (float rounding of values near 1).
TEST(Reconstruct, ALinearFieldIsReproducedInside) {
  const PatchMesh mesh = square_mesh();
  const auto ramp = [](const V& p) { return 1.0 + 0.3 * p.x() - 0.2 * p.y(); };
  const Eigen::MatrixXf vertex = reconstruct_vertices(mesh, face_means(mesh, ramp));
  EXPECT_LT(interior_error(mesh, vertex, ramp, 0.1).worst, 1e-4);
}

// A step (a shadow edge inside a surface): no vertex leaves the range of its own faces, so
// nothing overshoots the bright side or goes below the dark one (0: never negative).
TEST(Reconstruct, AStepMakesNoOvershootAndNothingNegative) {
  const PatchMesh mesh = square_mesh();
  const auto step = [](const V& p) { return p.x() < 0.52 ? 0.0 : 1.0; };
  Eigen::MatrixXf means(mesh.face_count(), 2);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    const V c = (mesh.point(t[0]) + mesh.point(t[1]) + mesh.point(t[2])) / 3;
    means(f, 0) = static_cast<float>(step(c));
    means(f, 1) = static_cast<float>(2.0 * (1.0 - step(c)));  // a second column, mirrored
  }
  const Eigen::MatrixXf vertex = reconstruct_vertices(mesh, means);
  for (int f = 0; f < mesh.face_count(); ++f)
    for (int v : mesh.triangle(f))
      for (int col = 0; col < 2; ++col) {
        EXPECT_GE(vertex(v, col), 0.0f);
        EXPECT_LE(vertex(v, col), col == 0 ? 1.0f : 2.0f);
      }
  // Far from the edge the sides keep their values exactly.
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double x = mesh.point(v).x();
    if (x < 0.4) {
      EXPECT_EQ(vertex(v, 0), 0.0f);
    }
    if (x > 0.65) {
      EXPECT_EQ(vertex(v, 0), 1.0f);
    }
  }
}

}  // namespace
}  // namespace relrad
