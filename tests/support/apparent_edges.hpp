// The pieces of an apparent mesh that lie on its patches' edges, and how far their apparent
// images bend: shared by test_apparent_mesh and bench_apparent_mesh, so both measure alike.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "view/apparent_mesh.hpp"
#include "view/observer_fields.hpp"

namespace relrad::test {

/// Calls visit(p, q, lo, hi) for every triangle edge p-q (scene frame, m) of mesh that lies on
/// an edge of its patch, lo < hi being that patch edge's vertex ids in patches. Pieces shared
/// by two triangles are visited twice.
template <class Visit>
void for_each_patch_edge_piece(const ApparentMesh& mesh, const PatchMesh& patches, Visit visit) {
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto corner = patches.triangle(mesh.triangle_patch[i]);
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d p = mesh.scene_position_m[mesh.triangles[i][e]];
      const Eigen::Vector3d q = mesh.scene_position_m[mesh.triangles[i][(e + 1) % 3]];
      for (int z = 0; z < 3; ++z) {
        const Eigen::Vector3d a = patches.point(corner[z]), b = patches.point(corner[(z + 1) % 3]);
        const Eigen::Vector3d u = (b - a).normalized();
        const auto off = [&](const Eigen::Vector3d& x) { return ((x - a) - (x - a).dot(u) * u).norm(); };
        // 1e-12 m: sub-vertices are exact barycentric mixes, up to rounding.
        if (off(p) < 1e-12 && off(q) < 1e-12) {
          visit(p, q, std::min(corner[z], corner[(z + 1) % 3]), std::max(corner[z], corner[(z + 1) % 3]));
          break;
        }
      }
    }
  }
}

/// Bend (radians) of the apparent image of the scene segment p-q, sampled at 15 points: finer
/// than the builder's 3 (apparent_bend), so the peak between those is found.
inline double sampled_bend(const ObserverFrame& frame, const Eigen::Vector3d& p,
                           const Eigen::Vector3d& q) {
  const Eigen::Vector3d ap = apparent_position(frame, p), aq = apparent_position(frame, q);
  const Eigen::Vector3d n = ap.cross(aq).normalized();
  double largest = 0.0;
  for (int k = 1; k < 16; ++k) {
    const Eigen::Vector3d m = apparent_position(frame, p + (q - p) * (k / 16.0)).normalized();
    largest = std::max(largest, std::asin(std::min(1.0, std::abs(n.dot(m)))));
  }
  return largest;
}

/// Largest sampled bend (radians) of the mesh's pieces on patch edges: the apparent lines of the
/// scene's edges, the deviation ApparentMeshOptions::max_edge_angle_deg bounds.
inline double largest_patch_edge_bend(const ApparentMesh& mesh, const PatchMesh& patches,
                                      const ObserverFrame& frame) {
  double largest = 0.0;
  for_each_patch_edge_piece(mesh, patches, [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q, int, int) {
    largest = std::max(largest, sampled_bend(frame, p, q));
  });
  return largest;
}

}  // namespace relrad::test
