#include "radiosity/link_transport.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "radiosity/cluster_tree.hpp"
#include "radiosity/hierarchy.hpp"

namespace relrad {

namespace {

// y += a x over n floats, the gather's inner loop (most links are flat to flat). An AVX2 clone
// where the CPU has it: mul then add as in the default clone (no FMA contraction without the
// fma target), so results are bitwise the same on either path.
__attribute__((target_clones("avx2", "default"))) void axpy(float* __restrict y, float a,
                                                            const float* __restrict x, int n) {
  for (int k = 0; k < n; ++k) y[k] += a * x[k];
}

}  // namespace

LinkTransport::LinkTransport(const ClusterTree& tree, const LinkSet& links, int bins)
    : m_tree(tree), m_links(links), m_bins(bins) {
  const int nodes = tree.node_count();
  m_vec.assign(nodes, -1);
  int count = 0;
  for (int n = 0; n < nodes; ++n)
    if (!tree.node(n).flat) m_vec[n] = count++;
  m_node_b.resize(nodes, bins);
  m_node_h.resize(nodes, bins);
  m_w.assign(static_cast<std::size_t>(3) * count * bins, 0.0f);
  m_i.assign(m_w.size(), 0.0f);
}

void LinkTransport::apply(const RowMatrix& b, RowMatrix& h) {
  pull(b);
  gather();
  push(h);
}

// Children follow parents in the node order, so a reverse sweep sees children first.
void LinkTransport::pull(const RowMatrix& b) {
  for (int n = m_tree.node_count() - 1; n >= 0; --n) {
    const ClusterNode& node = m_tree.node(n);
    if (node.leaf()) {
      m_node_b.row(n) = b.row(node.patch);
      continue;
    }
    const int c0 = node.child[0], c1 = node.child[1];
    const float w0 = static_cast<float>(m_tree.node(c0).area / node.area);
    m_node_b.row(n) = w0 * m_node_b.row(c0) + (1.0f - w0) * m_node_b.row(c1);
    if (m_vec[n] < 0) continue;
    for (int c = 0; c < 3; ++c) {
      float* w = vec(m_w, n, c);
      std::fill(w, w + m_bins, 0.0f);
      for (int child : {c0, c1}) {
        const ClusterNode& cn = m_tree.node(child);
        if (m_vec[child] >= 0) {
          const float* wc = vec(m_w, child, c);
          for (int k = 0; k < m_bins; ++k) w[k] += wc[k];
        } else {
          const float s = static_cast<float>(cn.area * cn.axis[c]);
          const float* bc = &m_node_b(child, 0);
          for (int k = 0; k < m_bins; ++k) w[k] += s * bc[k];
        }
      }
    }
  }
}

void LinkTransport::gather() {
  const int nodes = m_tree.node_count();
  tbb::parallel_for(tbb::blocked_range<int>(0, nodes, 256), [&](const tbb::blocked_range<int>& r) {
    std::vector<float> value(m_bins);
    for (int n = r.begin(); n != r.end(); ++n) {
      const ClusterNode& recv = m_tree.node(n);
      float* hn = &m_node_h(n, 0);
      std::fill(hn, hn + m_bins, 0.0f);
      float* in[3] = {nullptr, nullptr, nullptr};
      if (m_vec[n] >= 0)
        for (int c = 0; c < 3; ++c) {
          in[c] = vec(m_i, n, c);
          std::fill(in[c], in[c] + m_bins, 0.0f);
        }
      for (long long l = m_links.offsets[n]; l < m_links.offsets[n + 1]; ++l) {
        const int s = m_links.source[l];
        const float f = m_links.factor[l];
        if (m_vec[s] < 0 && m_vec[n] < 0) {  // flat to flat, most links: one fused pass
          axpy(hn, f, &m_node_b(s, 0), m_bins);
          continue;
        }
        const Eigen::Vector3d u = m_links.direction[l].cast<double>();
        if (m_vec[s] < 0) {
          const float* bs = &m_node_b(s, 0);
          for (int k = 0; k < m_bins; ++k) value[k] = f * bs[k];
        } else {
          // Radiosity of the source weighted by its patches' projected areas toward u.
          const double proj = m_tree.node(s).vector_area.dot(u);
          const float sx = static_cast<float>(f * u.x() / proj),
                      sy = static_cast<float>(f * u.y() / proj),
                      sz = static_cast<float>(f * u.z() / proj);
          const float *wx = vec(m_w, s, 0), *wy = vec(m_w, s, 1), *wz = vec(m_w, s, 2);
          for (int k = 0; k < m_bins; ++k) value[k] = sx * wx[k] + sy * wy[k] + sz * wz[k];
        }
        if (m_vec[n] < 0) {
          for (int k = 0; k < m_bins; ++k) hn[k] += value[k];
        } else {
          // Patch k of the receiver gets n_k . I: power A_n * value, shared by projected area.
          const double scale = recv.area / recv.vector_area.dot(-u);
          for (int c = 0; c < 3; ++c) {
            const float s = static_cast<float>(-u[c] * scale);
            for (int k = 0; k < m_bins; ++k) in[c][k] += s * value[k];
          }
        }
      }
    }
  });
}

void LinkTransport::push(RowMatrix& h) {
  for (int n = 0; n < m_tree.node_count(); ++n) {
    const ClusterNode& node = m_tree.node(n);
    if (node.leaf()) {
      h.row(node.patch) = m_node_h.row(n);
      continue;
    }
    for (int child : node.child) {
      const ClusterNode& cn = m_tree.node(child);
      float* hc = &m_node_h(child, 0);
      const float* hp = &m_node_h(n, 0);
      for (int k = 0; k < m_bins; ++k) hc[k] += hp[k];
      if (m_vec[n] < 0) continue;
      for (int c = 0; c < 3; ++c) {
        const float* ip = vec(m_i, n, c);
        if (m_vec[child] >= 0) {
          float* ic = vec(m_i, child, c);
          for (int k = 0; k < m_bins; ++k) ic[k] += ip[k];
        } else {
          const float s = static_cast<float>(cn.axis[c]);
          for (int k = 0; k < m_bins; ++k) hc[k] += s * ip[k];
        }
      }
    }
  }
}

}  // namespace relrad
