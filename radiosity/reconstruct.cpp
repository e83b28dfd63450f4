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

// The row of `values` that face f's corner i reads: per-face values (each corner its face's
// row) or per-corner ones (row 3 f + i, corner_gather.hpp).
using CornerRow = Eigen::Index (*)(int f, int i);
Eigen::Index face_row(int f, int) { return f; }
Eigen::Index corner_row(int f, int i) { return 3 * static_cast<Eigen::Index>(f) + i; }

// Per vertex, the area-weighted average of the rows its faces' corners there read.
// Accumulated in double, face by face in index order: deterministic and free of float drift.
Block vertex_average(const PatchMesh& mesh, const Block& values, CornerRow row) {
  Block sum = Block::Zero(mesh.vertex_count(), values.cols());
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(mesh.vertex_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const double a = mesh.area(f);
    const auto t = mesh.triangle(f);
    for (int i = 0; i < 3; ++i) {
      sum.row(t[i]) += a * values.row(row(f, i));
      weight[t[i]] += a;
    }
  }
  for (int v = 0; v < mesh.vertex_count(); ++v)
    if (weight[v] > 0.0) sum.row(v) /= weight[v];
  return sum;
}

// The smallest and largest value (per column) of those rows at each vertex; 0 for a vertex
// with no face.
void vertex_range(const PatchMesh& mesh, const Block& values, CornerRow row, Block& lo, Block& hi) {
  lo = Block::Zero(mesh.vertex_count(), values.cols());
  hi = lo;
  std::vector<bool> seen(mesh.vertex_count(), false);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int i = 0; i < 3; ++i) {
      const int v = t[i];
      const auto value = values.row(row(f, i));
      if (seen[v]) {
        lo.row(v) = lo.row(v).cwiseMin(value);
        hi.row(v) = hi.row(v).cwiseMax(value);
      } else {
        lo.row(v) = value;
        hi.row(v) = value;
        seen[v] = true;
      }
    }
  }
}

// Vertex values of the columns in b (see reconstruct_vertices), starting from `start` read as
// `row` says: b itself per face, or b's corner values (reconstruct_from_corners).
Block reconstruct_block(const PatchMesh& mesh, const Block& b, const Block& start, CornerRow row) {
  Block v = vertex_average(mesh, start, row);
  Block lo, hi;
  vertex_range(mesh, start, row, lo, hi);
  Block residual(mesh.face_count(), b.cols());
  for (int step = 0; step < reconstruction_corrections; ++step) {
    for (int f = 0; f < mesh.face_count(); ++f) {
      const auto t = mesh.triangle(f);
      residual.row(f) = b.row(f) - (v.row(t[0]) + v.row(t[1]) + v.row(t[2])) / 3.0;
    }
    v += vertex_average(mesh, residual, face_row);
    v = v.cwiseMax(lo).cwiseMin(hi);
  }
  return v;
}

// reconstruct_block over per_patch's columns, kBlockColumns at a time.
template <class Start>
Eigen::MatrixXf reconstruct_columns(const PatchMesh& mesh, const Eigen::MatrixXf& per_patch,
                                    const Start& start, CornerRow row) {
  Eigen::MatrixXf out(mesh.vertex_count(), per_patch.cols());
  for (Eigen::Index c = 0; c < per_patch.cols(); c += kBlockColumns) {
    const Eigen::Index w = std::min<Eigen::Index>(kBlockColumns, per_patch.cols() - c);
    const Block b = per_patch.middleCols(c, w).cast<double>();
    const Block s = start.middleCols(c, w).template cast<double>();
    out.middleCols(c, w) = reconstruct_block(mesh, b, s, row).cast<float>();
  }
  return out;
}

}  // namespace

Eigen::MatrixXf reconstruct_vertices(const PatchMesh& mesh, const Eigen::MatrixXf& per_patch) {
  return reconstruct_columns(mesh, per_patch, per_patch, face_row);
}

Eigen::MatrixXf reconstruct_from_corners(
    const PatchMesh& mesh, const Eigen::MatrixXf& per_patch,
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& corner) {
  return reconstruct_columns(mesh, per_patch, corner, corner_row);
}

}  // namespace relrad
