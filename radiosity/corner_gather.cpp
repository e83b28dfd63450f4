#include "radiosity/corner_gather.hpp"

#include <array>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "mesh/patch_mesh.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/hierarchy.hpp"

namespace relrad {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Per corner of leaf n's patch, E_i (see corner_irradiance_change), and D, per bin; false when
// no link of n takes part.
bool corner_shares(const PatchMesh& mesh, const ClusterTree& tree, const LinkSet& links,
                   const RowMatrix& b, int n, Eigen::ArrayXXd& point, Eigen::ArrayXd& mean) {
  const ClusterNode& node = tree.node(n);
  const auto t = mesh.triangle(node.patch);
  const std::array<Eigen::Vector3d, 3> corner{mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2])};
  const Eigen::Vector3d& normal = mesh.normal(node.patch);
  point.setZero();
  mean.setZero();
  bool any = false;
  for (long long l = links.offsets[n]; l < links.offsets[n + 1]; ++l) {
    const ClusterNode& source = tree.node(links.source[l]);
    if (!source.leaf() ||
        (source.centroid - node.centroid).norm() < corner_gather_near_factor * (source.radius + node.radius))
      continue;
    const auto ts = mesh.triangle(source.patch);
    const Eigen::Vector3d s0 = mesh.point(ts[0]), s1 = mesh.point(ts[1]), s2 = mesh.point(ts[2]);
    const double visible = links.visible.empty() ? 1.0 : links.visible[l] / 255.0;
    const Eigen::ArrayXd bs = b.row(source.patch).cast<double>().transpose().array();
    for (int i = 0; i < 3; ++i)
      point.row(i) += visible * point_triangle_form_factor(corner[i], normal, s0, s1, s2) * bs.transpose();
    mean += static_cast<double>(links.factor[l]) * bs;
    any = true;
  }
  return any;
}

}  // namespace

RowMatrix corner_irradiance_change(const PatchMesh& mesh, const ClusterTree& tree,
                                   const LinkSet& links, const RowMatrix& b) {
  const int bins = static_cast<int>(b.cols());
  RowMatrix out = RowMatrix::Zero(3 * static_cast<Eigen::Index>(mesh.face_count()), bins);
  // Each leaf writes its own patch's three rows: the same result for any thread count.
  tbb::parallel_for(tbb::blocked_range<int>(0, tree.node_count(), 64), [&](const tbb::blocked_range<int>& r) {
    Eigen::ArrayXXd point(3, bins);
    Eigen::ArrayXd mean(bins);
    for (int n = r.begin(); n != r.end(); ++n) {
      if (!tree.node(n).leaf() || !corner_shares(mesh, tree, links, b, n, point, mean)) continue;
      const Eigen::Index row = 3 * static_cast<Eigen::Index>(tree.node(n).patch);
      for (int k = 0; k < bins; ++k) {
        const double sum = point(0, k) + point(1, k) + point(2, k);
        if (!(sum > 0.0)) continue;
        for (int i = 0; i < 3; ++i)
          out(row + i, k) = static_cast<float>(mean[k] * (3.0 * point(i, k) / sum - 1.0));
      }
    }
  });
  return out;
}

}  // namespace relrad
