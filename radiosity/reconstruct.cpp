#include "radiosity/reconstruct.hpp"

#include "mesh/patch_mesh.hpp"

namespace relrad {

Eigen::MatrixXf reconstruct_vertices(const PatchMesh& mesh, const Eigen::MatrixXf& per_patch) {
  // Accumulate in double, face by face in index order: deterministic and free of float drift.
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(mesh.vertex_count(), per_patch.cols());
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(mesh.vertex_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const double a = mesh.area(f);
    for (int v : mesh.triangle(f)) {
      sum.row(v) += a * per_patch.row(f).cast<double>();
      weight[v] += a;
    }
  }
  for (int v = 0; v < mesh.vertex_count(); ++v)
    if (weight[v] > 0.0) sum.row(v) /= weight[v];
  return sum.cast<float>();
}

}  // namespace relrad
