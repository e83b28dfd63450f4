#include "radiosity/reconstruct.hpp"

#include <algorithm>
#include <vector>

#include "mesh/patch_mesh.hpp"

namespace relrad {

namespace {

// A few columns (bins) of per-face or per-vertex values, row-major: a face's values are adjacent.
using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Columns per block: the reconstruction is column by column, and blocks keep its scratch at
// a few doubles per face and vertex whatever the bin count.
constexpr int kBlockColumns = 8;

// Per vertex, the area-weighted average of the rows of per_face over the faces around it.
// Accumulated in double, face by face in index order: deterministic and free of float drift.
Block vertex_average(const PatchMesh& mesh, const Block& per_face) {
  Block sum = Block::Zero(mesh.vertex_count(), per_face.cols());
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(mesh.vertex_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const double a = mesh.area(f);
    for (int v : mesh.triangle(f)) {
      sum.row(v) += a * per_face.row(f);
      weight[v] += a;
    }
  }
  for (int v = 0; v < mesh.vertex_count(); ++v)
    if (weight[v] > 0.0) sum.row(v) /= weight[v];
  return sum;
}

// The smallest and largest value (per column) of the faces around each vertex; 0 for a vertex
// with no face.
void vertex_range(const PatchMesh& mesh, const Block& per_face, Block& lo, Block& hi) {
  lo = Block::Zero(mesh.vertex_count(), per_face.cols());
  hi = lo;
  std::vector<bool> seen(mesh.vertex_count(), false);
  for (int f = 0; f < mesh.face_count(); ++f)
    for (int v : mesh.triangle(f)) {
      if (seen[v]) {
        lo.row(v) = lo.row(v).cwiseMin(per_face.row(f));
        hi.row(v) = hi.row(v).cwiseMax(per_face.row(f));
      } else {
        lo.row(v) = per_face.row(f);
        hi.row(v) = per_face.row(f);
        seen[v] = true;
      }
    }
}

// Per vertex, the area-weighted average of the corner rows (row 3 f + i: face f's corner i)
// over the faces around it, and their smallest and largest value.
Block corner_average(const PatchMesh& mesh, const Block& corner, Block& lo, Block& hi) {
  Block sum = Block::Zero(mesh.vertex_count(), corner.cols());
  lo = sum;
  hi = sum;
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(mesh.vertex_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const double a = mesh.area(f);
    const auto t = mesh.triangle(f);
    for (int i = 0; i < 3; ++i) {
      const int v = t[i];
      const auto c = corner.row(3 * static_cast<Eigen::Index>(f) + i);
      sum.row(v) += a * c;
      lo.row(v) = weight[v] > 0.0 ? Block(lo.row(v).cwiseMin(c)) : Block(c);
      hi.row(v) = weight[v] > 0.0 ? Block(hi.row(v).cwiseMax(c)) : Block(c);
      weight[v] += a;
    }
  }
  for (int v = 0; v < mesh.vertex_count(); ++v)
    if (weight[v] > 0.0) sum.row(v) /= weight[v];
  return sum;
}

// Vertex values of the columns in b (see reconstruct_vertices); corner: empty, or b's corner
// values (reconstruct_from_corners).
Block reconstruct_block(const PatchMesh& mesh, const Block& b, const Block& corner) {
  Block lo, hi;
  Block v;
  if (corner.size() > 0) {
    v = corner_average(mesh, corner, lo, hi);
  } else {
    v = vertex_average(mesh, b);
    vertex_range(mesh, b, lo, hi);
  }
  Block residual(mesh.face_count(), b.cols());
  for (int step = 0; step < reconstruction_corrections; ++step) {
    for (int f = 0; f < mesh.face_count(); ++f) {
      const auto t = mesh.triangle(f);
      residual.row(f) = b.row(f) - (v.row(t[0]) + v.row(t[1]) + v.row(t[2])) / 3.0;
    }
    v += vertex_average(mesh, residual);
    v = v.cwiseMax(lo).cwiseMin(hi);
  }
  return v;
}

}  // namespace

Eigen::MatrixXf reconstruct_vertices(const PatchMesh& mesh, const Eigen::MatrixXf& per_patch) {
  Eigen::MatrixXf out(mesh.vertex_count(), per_patch.cols());
  for (Eigen::Index c = 0; c < per_patch.cols(); c += kBlockColumns) {
    const Eigen::Index w = std::min<Eigen::Index>(kBlockColumns, per_patch.cols() - c);
    const Block b = per_patch.middleCols(c, w).cast<double>();
    out.middleCols(c, w) = reconstruct_block(mesh, b, Block()).cast<float>();
  }
  return out;
}

Eigen::MatrixXf reconstruct_from_corners(
    const PatchMesh& mesh, const Eigen::MatrixXf& per_patch,
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& corner) {
  Eigen::MatrixXf out(mesh.vertex_count(), per_patch.cols());
  for (Eigen::Index c = 0; c < per_patch.cols(); c += kBlockColumns) {
    const Eigen::Index w = std::min<Eigen::Index>(kBlockColumns, per_patch.cols() - c);
    const Block b = per_patch.middleCols(c, w).cast<double>();
    const Block k = corner.middleCols(c, w).cast<double>();
    out.middleCols(c, w) = reconstruct_block(mesh, b, k).cast<float>();
  }
  return out;
}

}  // namespace relrad
