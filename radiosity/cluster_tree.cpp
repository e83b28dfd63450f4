#include "radiosity/cluster_tree.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>

#include "mesh/patch_mesh.hpp"

namespace relrad {

ClusterTree::ClusterTree(const PatchMesh& mesh, std::span<const double> emission_w_m2,
                         std::span<const double> max_reflectance, bool normal_classes) {
  const int n = mesh.face_count();
  m_order.resize(n);
  std::iota(m_order.begin(), m_order.end(), 0);
  m_leaf.assign(n, -1);
  m_nodes.reserve(std::max(1, 2 * n - 1));
  if (n > 0) build(mesh, emission_w_m2, max_reflectance, 0, n);
  m_area_prefix.resize(n + 1, 0.0);
  for (int k = 0; k < n; ++k) m_area_prefix[k + 1] = m_area_prefix[k] + mesh.area(m_order[k]);
  build_normal_classes(normal_classes);
}

// Children after parents: a reverse sweep merges each node's children's lists. A normal joins
// an existing class within 1e-5 rad of its first member (the flat test's angle).
void ClusterTree::build_normal_classes(bool enabled) {
  const int nodes = node_count();
  const double same = std::cos(1e-5);
  std::vector<std::vector<Eigen::Vector3d>> lists(nodes);
  for (int n = nodes - 1; n >= 0; --n) {
    ClusterNode& node = m_nodes[n];
    if (node.flat) {
      lists[n] = {node.axis};
      continue;
    }
    std::vector<Eigen::Vector3d>& list = lists[n];
    for (int c : node.child) {
      if (!m_nodes[c].classed) {
        list.clear();
        break;
      }
      for (const Eigen::Vector3d& v : lists[c]) {
        const bool known = std::any_of(list.begin(), list.end(),
                                       [&](const Eigen::Vector3d& w) { return w.dot(v) >= same; });
        if (!known) list.push_back(v);
      }
      if (static_cast<int>(list.size()) > max_normal_classes) break;
    }
    node.classed = enabled && !list.empty() && static_cast<int>(list.size()) <= max_normal_classes;
    if (!node.classed) list.clear();
  }
  m_class_offsets.assign(nodes + 1, 0);
  for (int n = 0; n < nodes; ++n)
    m_class_offsets[n + 1] = m_class_offsets[n] + static_cast<int>(lists[n].size());
  m_class_normals.reserve(m_class_offsets[nodes]);
  for (const auto& list : lists)
    m_class_normals.insert(m_class_normals.end(), list.begin(), list.end());
}

int ClusterTree::build(const PatchMesh& mesh, std::span<const double> emission,
                       std::span<const double> reflectance, int first, int count) {
  const int index = static_cast<int>(m_nodes.size());
  m_nodes.emplace_back();
  Eigen::AlignedBox3d box, centroids;
  double area = 0.0, max_emission = 0.0, max_rho = 0.0;
  Eigen::Vector3d vector_area = Eigen::Vector3d::Zero(), weighted = Eigen::Vector3d::Zero();
  for (int k = first; k < first + count; ++k) {
    const int f = m_order[k];
    for (int v : mesh.triangle(f)) box.extend(mesh.point(v));
    centroids.extend(mesh.centroid(f));
    area += mesh.area(f);
    vector_area += mesh.area(f) * mesh.normal(f);
    weighted += mesh.area(f) * mesh.centroid(f);
    max_emission = std::max(max_emission, emission[f]);
    max_rho = std::max(max_rho, reflectance[f]);
  }
  ClusterNode node;
  node.box = box;
  node.vector_area = vector_area;
  node.centroid = weighted / area;
  // Cone axis along the vector area (the first normal when the patches cancel out).
  const double va = vector_area.norm();
  node.axis = va > 1e-12 * area ? Eigen::Vector3d(vector_area / va) : mesh.normal(m_order[first]);
  double min_cos = 1.0;
  for (int k = first; k < first + count; ++k)
    min_cos = std::min(min_cos, node.axis.dot(mesh.normal(m_order[k])));
  node.cone = std::acos(std::clamp(min_cos, -1.0, 1.0));
  node.flat = node.cone < 1e-5;
  node.cos_cone = std::cos(node.cone);
  node.sin_cone = std::sin(node.cone);
  node.max_reflectance = max_rho;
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
  // Emitters never share a node with non-emitters: a cluster link carries its source's area-
  // averaged radiosity with its area-averaged form factor, and an emitter's neighbours (the
  // ceiling around and behind a lamp) see far less of the room than the emitter does, so a
  // mixed node under-transports the emitted power (22 % of it lost at refine_epsilon 0.2).
  const auto emits = [&](int f) { return emission[f] > 0.0; };
  const auto begin = m_order.begin() + first, end = begin + count;
  const int emitters = static_cast<int>(std::count_if(begin, end, emits));
  if (emitters > 0 && emitters < count) {
    std::stable_partition(begin, end, emits);  // stable: deterministic order
    node.child[0] = build(mesh, emission, reflectance, first, emitters);
    node.child[1] = build(mesh, emission, reflectance, first + emitters, count - emitters);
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
  node.child[0] = build(mesh, emission, reflectance, first, half);
  node.child[1] = build(mesh, emission, reflectance, first + half, count - half);
  m_nodes[index] = node;
  return index;
}

int ClusterTree::class_of(int n, const Eigen::Vector3d& v) const {
  const auto classes = normal_classes(n);
  int best = 0;
  for (int j = 1; j < static_cast<int>(classes.size()); ++j)
    if (classes[j].dot(v) > classes[best].dot(v)) best = j;
  return best;
}

int ClusterTree::sample_patch(int n, double u, std::span<const double> prefix) const {
  if (prefix.empty()) prefix = m_area_prefix;
  const ClusterNode& node = m_nodes[n];
  const double lo = prefix[node.first];
  const double target = lo + u * (prefix[node.first + node.count] - lo);
  const auto begin = prefix.begin() + node.first + 1;
  const auto end = prefix.begin() + node.first + node.count;
  const int k = static_cast<int>(std::upper_bound(begin, end, target) - begin);
  return m_order[node.first + std::min(k, node.count - 1)];
}

}  // namespace relrad
