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

// Vertex values of the columns in b (see reconstruct_vertices).
Block reconstruct_block(const PatchMesh& mesh, const Block& b) {
  Block v = vertex_average(mesh, b);
  Block lo, hi;
  vertex_range(mesh, b, lo, hi);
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
    out.middleCols(c, w) = reconstruct_block(mesh, b).cast<float>();
  }
  return out;
}

}  // namespace relrad
