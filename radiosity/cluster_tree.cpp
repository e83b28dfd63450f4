#include "radiosity/cluster_tree.hpp"

#include <algorithm>
#include <numeric>

#include <Eigen/Geometry>

#include "mesh/patch_mesh.hpp"

namespace relrad {

ClusterTree::ClusterTree(const PatchMesh& mesh, std::span<const double> emission_w_m2) {
  const int n = mesh.face_count();
  m_order.resize(n);
  std::iota(m_order.begin(), m_order.end(), 0);
  m_leaf.assign(n, -1);
  m_nodes.reserve(std::max(1, 2 * n - 1));
  if (n > 0) build(mesh, emission_w_m2, 0, n);
  m_area_prefix.resize(n + 1, 0.0);
  for (int k = 0; k < n; ++k) m_area_prefix[k + 1] = m_area_prefix[k] + mesh.area(m_order[k]);
}

int ClusterTree::build(const PatchMesh& mesh, std::span<const double> emission, int first,
                       int count) {
  const int index = static_cast<int>(m_nodes.size());
  m_nodes.emplace_back();
  Eigen::AlignedBox3d box, centroids;
  double area = 0.0, max_emission = 0.0;
  for (int k = first; k < first + count; ++k) {
    const int f = m_order[k];
    for (int v : mesh.triangle(f)) box.extend(mesh.point(v));
    centroids.extend(mesh.centroid(f));
    area += mesh.area(f);
    max_emission = std::max(max_emission, emission[f]);
  }
  ClusterNode node;
  node.center = box.center();
  node.radius = 0.5 * box.diagonal().norm();
  node.area = area;
  node.max_emission = max_emission;
  node.first = first;
  node.count = count;
  if (count == 1) {
    node.patch = m_order[first];
    m_leaf[node.patch] = index;
    m_nodes[index] = node;
    return index;
  }
  int axis = 0;
  centroids.diagonal().maxCoeff(&axis);
  const int half = count / 2;
  // Ties broken by patch index so the split is the same on every run and platform.
  std::nth_element(m_order.begin() + first, m_order.begin() + first + half,
                   m_order.begin() + first + count, [&](int a, int b) {
                     const double ca = mesh.centroid(a)[axis], cb = mesh.centroid(b)[axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  node.child[0] = build(mesh, emission, first, half);
  node.child[1] = build(mesh, emission, first + half, count - half);
  m_nodes[index] = node;
  return index;
}

int ClusterTree::sample_patch(int n, double u) const {
  const ClusterNode& node = m_nodes[n];
  const double lo = m_area_prefix[node.first];
  const double target = lo + u * (m_area_prefix[node.first + node.count] - lo);
  const auto begin = m_area_prefix.begin() + node.first + 1;
  const auto end = m_area_prefix.begin() + node.first + node.count;
  const int k = static_cast<int>(std::upper_bound(begin, end, target) - begin);
  return m_order[node.first + std::min(k, node.count - 1)];
}

}  // namespace relrad
