#include "radiosity/class_transport.hpp"

#include <algorithm>

#include "radiosity/cluster_tree.hpp"

namespace relrad {

ClassTransport::ClassTransport(const ClusterTree& tree, int bins, std::span<const double> node_open)
    : m_tree(tree), m_bins(bins) {
  const int nodes = tree.node_count();
  m_base.assign(nodes, -1);
  m_count.assign(nodes, 0);
  m_flat_up.assign(nodes, -1);
  m_open.assign(nodes, 1.0);
  if (!node_open.empty()) m_open.assign(node_open.begin(), node_open.end());
  int classes = 0;
  for (int n = 0; n < nodes; ++n) {
    const ClusterNode& node = tree.node(n);
    if (node.flat || !node.classed) continue;
    m_base[n] = classes;
    m_count[n] = static_cast<int>(tree.normal_classes(n).size());
    classes += m_count[n];
    for (const Eigen::Vector3d& v : tree.normal_classes(n)) m_normal.push_back(v);
  }
  m_up.assign(classes, -1);
  m_area.assign(classes, 0.0);
  m_area_all.assign(classes, 0.0);
  for (int n = 0; n < nodes; ++n) {
    if (!holds(n)) continue;
    for (int c : tree.node(n).child) {
      const ClusterNode& cn = tree.node(c);
      if (cn.flat) {
        m_flat_up[c] = best_class(n, cn.axis);
      } else {
        for (int j = m_base[c]; j < m_base[c] + m_count[c]; ++j) m_up[j] = best_class(n, m_normal[j]);
      }
    }
  }
  for (int n = nodes - 1; n >= 0; --n) {  // children first
    if (!holds(n)) continue;
    for (int c : tree.node(n).child) {
      if (holds(c)) {
        for (int j = m_base[c]; j < m_base[c] + m_count[c]; ++j) {
          m_area[m_up[j]] += m_area[j];
          m_area_all[m_up[j]] += m_area_all[j];
        }
      } else {
        m_area[m_flat_up[c]] += tree.node(c).area * m_open[c];
        m_area_all[m_flat_up[c]] += tree.node(c).area;
      }
    }
  }
  m_w.assign(static_cast<std::size_t>(classes) * bins, 0.0f);
  m_i.assign(m_w.size(), 0.0f);
}

// The class of held node n closest to `normal` (the normal itself, within the 1e-5 rad the
// tree merged classes by).
int ClassTransport::best_class(int n, const Eigen::Vector3d& normal) const {
  int best = m_base[n];
  for (int j = m_base[n]; j < m_base[n] + m_count[n]; ++j)
    if (m_normal[j].dot(normal) > m_normal[best].dot(normal)) best = j;
  return best;
}

void ClassTransport::pull(int n, const float* node_b) {
  for (int j = m_base[n]; j < m_base[n] + m_count[n]; ++j) std::fill(w(j), w(j) + m_bins, 0.0f);
  for (int c : m_tree.node(n).child) {
    if (holds(c)) {
      for (int j = 0; j < m_count[c]; ++j) {
        float* to = w(m_up[m_base[c] + j]);
        const float* from = w(m_base[c] + j);
        for (int k = 0; k < m_bins; ++k) to[k] += from[k];
      }
      continue;
    }
    const float s = static_cast<float>(m_tree.node(c).area * m_open[c]);
    float* to = w(m_flat_up[c]);
    const float* b = node_b + static_cast<std::size_t>(c) * m_bins;
    for (int k = 0; k < m_bins; ++k) to[k] += s * b[k];
  }
}

void ClassTransport::source_factors(int n, const float* share, float* factor) const {
  for (int j = 0; j < m_count[n]; ++j) {
    const double area = m_area[m_base[n] + j];
    factor[j] = area > 0.0 ? static_cast<float>(share[j] / area) : 0.0f;
  }
}

void ClassTransport::receiver_factors(int n, const float* share, float* factor) const {
  for (int j = 0; j < m_count[n]; ++j) {
    const int k = m_base[n] + j;
    // A class whose rays arrived but whose open fraction came out 0 takes its share over its
    // whole area; its push, weighted by the open fraction, then loses it.
    const double area = m_area[k] > 0.0 ? m_area[k] : m_area_all[k];
    factor[j] = area > 0.0 ? static_cast<float>(share[j] * m_tree.node(n).area / area) : 0.0f;
  }
}

void ClassTransport::radiate(int n, const float* factor, float f, float* value) const {
  std::fill(value, value + m_bins, 0.0f);
  for (int j = 0; j < m_count[n]; ++j) {
    if (factor[j] == 0.0f) continue;
    const float s = f * factor[j];
    const float* from = &m_w[static_cast<std::size_t>(m_base[n] + j) * m_bins];
    for (int k = 0; k < m_bins; ++k) value[k] += s * from[k];
  }
}

void ClassTransport::clear(int n) {
  for (int j = m_base[n]; j < m_base[n] + m_count[n]; ++j)
    std::fill(irr(j), irr(j) + m_bins, 0.0f);
}

void ClassTransport::receive(int n, const float* factor, const float* value) {
  for (int j = 0; j < m_count[n]; ++j) {
    if (factor[j] == 0.0f) continue;
    float* to = irr(m_base[n] + j);
    for (int k = 0; k < m_bins; ++k) to[k] += factor[j] * value[k];
  }
}

void ClassTransport::push(int c, float* hc) {
  if (holds(c)) {
    for (int j = 0; j < m_count[c]; ++j) {
      float* to = irr(m_base[c] + j);
      const float* from = irr(m_up[m_base[c] + j]);
      for (int k = 0; k < m_bins; ++k) to[k] += from[k];
    }
    return;
  }
  const float s = static_cast<float>(m_open[c]);
  const float* from = irr(m_flat_up[c]);
  for (int k = 0; k < m_bins; ++k) hc[k] += s * from[k];
}

}  // namespace relrad
