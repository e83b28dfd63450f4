#include "radiosity/class_transport.hpp"

#include <algorithm>

#include "radiosity/cluster_tree.hpp"

namespace relrad {

ClassTransport::ClassTransport(const ClusterTree& tree, int bins, std::span<const double> node_open,
                               std::span<const double> source_open)
    : m_tree(tree), m_bins(bins) {
  const int nodes = tree.node_count();
  m_base.assign(nodes, -1);
  m_count.assign(nodes, 0);
  m_flat_up.assign(nodes, -1);
  m_open.assign(nodes, 1.0);
  if (!node_open.empty()) m_open.assign(node_open.begin(), node_open.end());
  m_source_open = m_open;
  if (!source_open.empty()) m_source_open.assign(source_open.begin(), source_open.end());
  int classes = 0;
  for (int n = 0; n < nodes; ++n) {
    const ClusterNode& node = tree.node(n);
    if (node.flat || !node.classed) continue;
    m_base[n] = classes;
    m_count[n] = static_cast<int>(tree.normal_classes(n).size());
    classes += m_count[n];
  }
  m_up.assign(classes, -1);
  m_area.assign(classes, 0.0);
  m_source_area.assign(classes, 0.0);
  m_area_all.assign(classes, 0.0);
  m_centroid.assign(classes, Eigen::Vector3d::Zero());
  m_own.assign(classes, Eigen::Vector3d::Zero());
  m_inherited.assign(classes, Eigen::Vector3d::Zero());
  for (int n = 0; n < nodes; ++n) {
    if (!holds(n)) continue;
    for (int c : tree.node(n).child) {
      const ClusterNode& cn = tree.node(c);
      if (cn.flat) {
        m_flat_up[c] = m_base[n] + tree.class_of(n, cn.axis);
      } else {
        for (int j = 0; j < m_count[c]; ++j)
          m_up[m_base[c] + j] = m_base[n] + tree.class_of(n, tree.normal_classes(c)[j]);
      }
    }
  }
  for (int n = nodes - 1; n >= 0; --n) {  // children first
    if (!holds(n)) continue;
    for (int c : tree.node(n).child) {
      if (holds(c)) {
        for (int j = m_base[c]; j < m_base[c] + m_count[c]; ++j) {
          m_area[m_up[j]] += m_area[j];
          m_source_area[m_up[j]] += m_source_area[j];
          m_area_all[m_up[j]] += m_area_all[j];
          m_centroid[m_up[j]] += m_area_all[j] * m_centroid[j];  // a sum until divided below
        }
      } else {
        const ClusterNode& cn = tree.node(c);
        m_area[m_flat_up[c]] += cn.area * m_open[c];
        m_source_area[m_flat_up[c]] += cn.area * m_source_open[c];
        m_area_all[m_flat_up[c]] += cn.area;
        m_centroid[m_flat_up[c]] += cn.area * cn.centroid;
      }
    }
    for (int j = m_base[n]; j < m_base[n] + m_count[n]; ++j)
      if (m_area_all[j] > 0.0) m_centroid[j] /= m_area_all[j];
  }
  m_w.assign(static_cast<std::size_t>(classes) * bins, 0.0f);
  m_i.assign(m_w.size(), 0.0f);
}

const Eigen::Vector3d& ClassTransport::normal(int n, int j) const {
  return m_tree.normal_classes(n)[j];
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
    const float s = static_cast<float>(m_tree.node(c).area * m_source_open[c]);
    float* to = w(m_flat_up[c]);
    const float* b = node_b + static_cast<std::size_t>(c) * m_bins;
    for (int k = 0; k < m_bins; ++k) to[k] += s * b[k];
  }
}

void ClassTransport::source_factors(int n, const float* share, float* factor) const {
  for (int j = 0; j < m_count[n]; ++j) {
    const double area = m_source_area[m_base[n] + j];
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
  for (int j = m_base[n]; j < m_base[n] + m_count[n]; ++j) {
    std::fill(irr(j), irr(j) + m_bins, 0.0f);
    m_own[j].setZero();
    m_inherited[j].setZero();
  }
}

void ClassTransport::receive(int n, const float* factor, const float* value) {
  for (int j = 0; j < m_count[n]; ++j) {
    if (factor[j] == 0.0f) continue;
    float* to = irr(m_base[n] + j);
    for (int k = 0; k < m_bins; ++k) to[k] += factor[j] * value[k];
  }
}

void ClassTransport::push(int n, std::span<const float> width_nm, float* const hc[2],
                          Eigen::Vector3d* const inherited[2]) {
  // The parts of node n's classes: each child's classes, or a flat child as one part.
  struct Part {
    int side, to, from;  // to: the child's class (-1: a flat child), from: n's class
    double factor;
  };
  Part parts[2 * ClusterTree::max_normal_classes + 2];
  int count = 0;
  double power[ClusterTree::max_normal_classes] = {}, total[ClusterTree::max_normal_classes] = {};
  for (int j = 0; j < m_count[n]; ++j)
    for (std::size_t k = 0; k < width_nm.size(); ++k)
      total[j] += static_cast<double>(width_nm[k]) * irr(m_base[n] + j)[k];
  // Part k of child `side` (k: the child's class, -1 for a flat child): its linear factor.
  const auto add = [&](int side, int k) {
    const int c = m_tree.node(n).child[side];
    const int from = k >= 0 ? m_up[k] : m_flat_up[c];
    const int j = from - m_base[n];
    const Eigen::Vector3d& at = k >= 0 ? m_centroid[k] : m_tree.node(c).centroid;
    const double area = k >= 0 ? m_area[k] : m_tree.node(c).area * m_open[c];
    double f = 1.0;
    if (total[j] > 0.0) {
      const Eigen::Vector3d g = m_own[from] + m_inherited[from];
      f = std::max(0.0, 1.0 + g.dot(at - m_centroid[from]) / total[j]);
    }
    parts[count++] = {side, k, from, f};
    power[j] += area * f;
  };
  for (int side = 0; side < 2; ++side) {
    const int c = m_tree.node(n).child[side];
    if (!holds(c)) {
      add(side, -1);
      continue;
    }
    for (int k = m_base[c]; k < m_base[c] + m_count[c]; ++k) add(side, k);
  }
  for (int p = 0; p < count; ++p) {
    const Part& part = parts[p];
    const int j = part.from - m_base[n];
    const float scale = static_cast<float>(
        power[j] > 0.0 ? part.factor * m_area[part.from] / power[j] : 1.0);
    const float* from = irr(part.from);
    const Eigen::Vector3d g = m_own[part.from] + m_inherited[part.from];
    if (part.to >= 0) {
      float* to = irr(part.to);
      for (int k = 0; k < m_bins; ++k) to[k] += scale * from[k];
      m_inherited[part.to] = g;
      continue;
    }
    const int c = m_tree.node(n).child[part.side];
    const float s = scale * static_cast<float>(m_open[c]);
    for (int k = 0; k < m_bins; ++k) hc[part.side][k] += s * from[k];
    if (inherited[part.side]) *inherited[part.side] = g;
  }
}

}  // namespace relrad
