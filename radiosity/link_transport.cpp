#include "radiosity/link_transport.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "radiosity/cluster_tree.hpp"
#include "radiosity/hierarchy.hpp"
#include "radiosity/link_oracle.hpp"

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

LinkTransport::LinkTransport(const ClusterTree& tree, const LinkSet& links,
                             std::span<const float> width_nm, bool gradient_push,
                             std::span<const double> open_fraction,
                             std::span<const double> node_open)
    : m_tree(tree), m_links(links), m_bins(static_cast<int>(width_nm.size())),
      m_width(width_nm.begin(), width_nm.end()), m_gradient_push(gradient_push) {
  const int bins = m_bins;
  const int nodes = tree.node_count();
  m_vec.assign(nodes, -1);
  int count = 0;
  for (int n = 0; n < nodes; ++n)
    if (!tree.node(n).flat) m_vec[n] = count++;
  m_node_b.resize(nodes, bins);
  m_node_h.resize(nodes, bins);
  m_w.assign(static_cast<std::size_t>(3) * count * bins, 0.0f);
  m_i.assign(m_w.size(), 0.0f);
  if (!open_fraction.empty()) {
    m_open.assign(nodes, 0.0);
    m_open_vector.assign(nodes, Eigen::Vector3d::Zero());
    for (int n = nodes - 1; n >= 0; --n) {  // children follow parents
      const ClusterNode& node = tree.node(n);
      if (node.leaf()) {
        m_open[n] = open_fraction[node.patch];
        m_open_vector[n] = node.area * m_open[n] * node.axis;
        continue;
      }
      const ClusterNode &c0 = tree.node(node.child[0]), &c1 = tree.node(node.child[1]);
      m_open[n] = (c0.area * m_open[node.child[0]] + c1.area * m_open[node.child[1]]) / node.area;
      m_open_vector[n] = m_open_vector[node.child[0]] + m_open_vector[node.child[1]];
    }
  }
  // The receiving side's weights at the pushing node's scale (node_open_fractions), the
  // vector sums as the vector push delivers them: n_c . I x open_c to a flat child, the vector
  // itself to a non-flat one, whose own children's weights then share it. The source side
  // keeps the patches' own weights (a cluster radiates what its open parts show).
  m_source_open = m_open;
  m_source_open_vector = m_open_vector;
  if (!node_open.empty() && !m_open.empty()) {
    m_open.assign(node_open.begin(), node_open.end());
    for (int n = nodes - 1; n >= 0; --n) {  // children follow parents
      const ClusterNode& node = tree.node(n);
      if (node.leaf()) {
        m_open_vector[n] = node.area * m_open[n] * node.axis;
        continue;
      }
      m_open_vector[n].setZero();
      for (int c : node.child)
        m_open_vector[n] += tree.node(c).flat ? Eigen::Vector3d(m_open[c] * tree.node(c).vector_area)
                                              : m_open_vector[c];
    }
  }
  m_classes.emplace(tree, bins, m_open, m_source_open);
  set_class_factors();
  if (m_gradient_push) {
    m_node_bsum.assign(nodes, 0.0);
    m_own_gradient.assign(nodes, Eigen::Vector3d::Zero());
  }
}

// Per link with a per-class end, in each receiver's link order (LinkSet::class_shares): the
// source's class factors, then the receiver's (ClassTransport); and per link which of its ends
// are class ends, so that the gather, run every iteration, does not test their facing again.
void LinkTransport::set_class_factors() {
  const int nodes = m_tree.node_count();
  const ClassTransport& classes = *m_classes;
  m_factors.assign(m_links.class_shares.size(), 0.0f);
  if (m_factors.empty()) return;
  m_class_ends.assign(m_links.source.size(), 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nodes, 256), [&](const tbb::blocked_range<int>& r) {
    for (int n = r.begin(); n != r.end(); ++n) {
      long long at = m_links.class_offsets[n];
      for (long long l = m_links.offsets[n]; l < m_links.offsets[n + 1]; ++l) {
        const int s = m_links.source[l];
        if (class_end(m_tree.node(s), m_tree.node(n))) {
          classes.source_factors(s, &m_links.class_shares[at], &m_factors[at]);
          at += classes.classes(s);
          m_class_ends[l] |= kSourceEnd;
        }
        if (class_end(m_tree.node(n), m_tree.node(s))) {
          classes.receiver_factors(n, &m_links.class_shares[at], &m_factors[at]);
          at += classes.classes(n);
          m_class_ends[l] |= kReceiverEnd;
        }
      }
    }
  });
}

// Gradient (1/m) in the receiver's plane of ln K, K(x) = cos(x) cos(y) / r^2 from x to the
// source centroid y: the relative rate at which one link's irradiance changes across the
// receiver. cos(y) counts only for a flat source (a non-flat one radiates through its vector
// area, about isotropically). At most 1 / radius, so the linear push stays within [0, 2] x.
Eigen::Vector3d LinkTransport::kernel_gradient(int receiver, int source) const {
  const ClusterNode& a = m_tree.node(receiver);
  return kernel_gradient_at(a.centroid, a.axis, a.radius, m_tree.node(source));
}

// The same for a plane through `centroid` with unit normal `axis` (a flat node, or one normal
// class of a per-class node), limited to 1 / radius.
Eigen::Vector3d LinkTransport::kernel_gradient_at(const Eigen::Vector3d& centroid,
                                                  const Eigen::Vector3d& axis, double radius,
                                                  const ClusterNode& b) {
  const Eigen::Vector3d w = b.centroid - centroid;
  const double r2 = w.squaredNorm();
  if (!(r2 > 0.0) || axis.dot(w) <= 0.0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d g = 4.0 * w / r2;  // the r^-4 of cos cos / r^2 with unnormalised cosines
  const double cb = -b.axis.dot(w);
  if (b.flat && cb > 0.0) g += b.axis / cb;
  g -= axis * axis.dot(g);  // the cos(x) term is normal to the plane: it drops out here
  const double limit = 1.0 / std::max(radius, 1e-300);
  const double norm = g.norm();
  return norm > limit ? Eigen::Vector3d(g * (limit / norm)) : g;
}

// Per class of per-class receiver n, the gradient of the bin-summed irradiance its link from
// s brings: the class's part (factor_j f times the source's bin sum) times the kernel's
// gradient in the class's plane from its centroid.
void LinkTransport::class_gradients(int n, int s, float f, const float* factor) {
  const ClusterNode& source = m_tree.node(s);
  for (int j = 0; j < m_classes->classes(n); ++j) {
    if (factor[j] == 0.0f) continue;
    const double irradiance = static_cast<double>(factor[j]) * f * m_node_bsum[s];
    m_classes->add_gradient(n, j, irradiance * kernel_gradient_at(m_classes->centroid(n, j),
                                                                   m_classes->normal(n, j),
                                                                   m_tree.node(n).radius, source));
  }
}

// Gradient (W m^-3) in node n's plane of the bin-summed irradiance its own links bring, from
// the sources' bin-summed radiosities bsum (W m^-2, per node).
Eigen::Vector3d LinkTransport::links_gradient(int n, const std::vector<double>& bsum) const {
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  for (long long l = m_links.offsets[n]; l < m_links.offsets[n + 1]; ++l)
    grad += m_links.factor[l] * bsum[m_links.source[l]] * kernel_gradient(n, m_links.source[l]);
  return grad;
}

// Projected area of node n toward u (m^2): open-weighted when open fractions are given, unless
// the node's open part does not face u at all.
double LinkTransport::projected(int n, const Eigen::Vector3d& u, bool receiver) const {
  const double all = m_tree.node(n).vector_area.dot(u);
  if (m_open.empty()) return all;
  const double open = (receiver ? m_open_vector : m_source_open_vector)[n].dot(u);
  return open > 1e-9 * std::abs(all) ? open : all;
}

// Per node, its area-weighted mean bin-summed radiosity under b (W m^-2).
std::vector<double> LinkTransport::node_bsum(const RowMatrix& b) const {
  const int nodes = m_tree.node_count();
  std::vector<double> bsum(nodes, 0.0);
  for (int n = nodes - 1; n >= 0; --n) {  // children first: area-weighted node means
    const ClusterNode& node = m_tree.node(n);
    if (node.leaf()) {
      for (int k = 0; k < m_bins; ++k) bsum[n] += static_cast<double>(m_width[k]) * b(node.patch, k);
    } else if (node.area > 0.0) {
      for (int c : node.child) bsum[n] += m_tree.node(c).area * bsum[c] / node.area;
    }
  }
  return bsum;
}

std::vector<double> LinkTransport::patch_penumbra_irradiance(const RowMatrix& b, int patches) const {
  const std::vector<double> bsum = node_bsum(b);
  std::vector<double> out(patches, 0.0);
  if (m_links.visible.empty()) return out;
  tbb::parallel_for(tbb::blocked_range<int>(0, m_tree.node_count(), 256), [&](const tbb::blocked_range<int>& r) {
    for (int n = r.begin(); n != r.end(); ++n) {
      const ClusterNode& node = m_tree.node(n);
      if (!node.leaf() || node.patch < 0 || node.patch >= patches) continue;
      double sum = 0.0;
      for (long long l = m_links.offsets[n]; l < m_links.offsets[n + 1]; ++l)
        if (m_links.visible[l] < 255 && m_links.visible[l] > 0)
          sum += m_links.factor[l] * bsum[m_links.source[l]] * 255.0 / m_links.visible[l];
      out[node.patch] = sum;
    }
  });
  return out;
}

std::vector<double> LinkTransport::patch_irradiance_gradient(const RowMatrix& b, int patches) const {
  const int nodes = m_tree.node_count();
  const std::vector<double> bsum = node_bsum(b);
  std::vector<Eigen::Vector3d> total(nodes, Eigen::Vector3d::Zero());
  tbb::parallel_for(tbb::blocked_range<int>(0, nodes, 256), [&](const tbb::blocked_range<int>& r) {
    for (int n = r.begin(); n != r.end(); ++n) {
      if (m_tree.node(n).flat) total[n] = links_gradient(n, bsum);  // others have no one plane
    }
  });
  std::vector<double> out(patches, 0.0);
  for (int n = 0; n < nodes; ++n) {  // parents first: a flat node's light reaches its parts
    const ClusterNode& node = m_tree.node(n);
    if (node.leaf()) {
      if (node.patch >= 0 && node.patch < patches) out[node.patch] = total[n].norm();
      continue;
    }
    if (!node.flat) continue;
    for (int c : node.child) {
      const Eigen::Vector3d& axis = m_tree.node(c).axis;
      total[c] += total[n] - axis * axis.dot(total[n]);
    }
  }
  return out;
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
      if (m_gradient_push) {
        double sum = 0.0;
        for (int k = 0; k < m_bins; ++k) sum += static_cast<double>(m_width[k]) * b(node.patch, k);
        m_node_bsum[n] = sum;
      }
      continue;
    }
    const int c0 = node.child[0], c1 = node.child[1];
    // Open-weighted (when open fractions are given): a cluster radiates the radiosity of its
    // open parts, the parts its links' rays mostly leave from; a covered part's radiosity
    // (none, once the push keeps light off it) would dilute it and lose its neighbours' power.
    const double a0 = m_tree.node(c0).area * (m_open.empty() ? 1.0 : m_source_open[c0]);
    const double a1 = m_tree.node(c1).area * (m_open.empty() ? 1.0 : m_source_open[c1]);
    const float w0 = static_cast<float>(a0 + a1 > 0.0 ? a0 / (a0 + a1)
                                                      : m_tree.node(c0).area / node.area);
    m_node_b.row(n) = w0 * m_node_b.row(c0) + (1.0f - w0) * m_node_b.row(c1);
    if (m_gradient_push) m_node_bsum[n] = w0 * m_node_bsum[c0] + (1.0 - w0) * m_node_bsum[c1];
    if (m_classes->holds(n)) m_classes->pull(n, m_node_b.data());
    if (m_vec[n] >= 0) pull_vector(n);
  }
}

// W = sum_k A_k open_k B_k n_k of vector node n from its children's (all pulled).
void LinkTransport::pull_vector(int n) {
  float* const w[3] = {vec(m_w, n, 0), vec(m_w, n, 1), vec(m_w, n, 2)};
  for (float* row : w) std::fill(row, row + m_bins, 0.0f);
  for (int child : m_tree.node(n).child) {
    const ClusterNode& cn = m_tree.node(child);
    for (int c = 0; c < 3; ++c) {
      if (m_vec[child] >= 0) {
        const float* wc = vec(m_w, child, c);
        for (int k = 0; k < m_bins; ++k) w[c][k] += wc[k];
      } else {
        const float s =
            static_cast<float>(cn.area * cn.axis[c] * (m_open.empty() ? 1.0 : m_source_open[child]));
        const float* bc = &m_node_b(child, 0);
        for (int k = 0; k < m_bins; ++k) w[c][k] += s * bc[k];
      }
    }
  }
}

void LinkTransport::radiate(int s, const float* factor, const Eigen::Vector3d& u, float f,
                            float* value) const {
  if (factor) {
    m_classes->radiate(s, factor, f, value);
  } else if (m_vec[s] >= 0) {
    // Radiosity of the source weighted by its patches' projected areas toward u.
    const double proj = projected(s, u, false);
    const float sx = static_cast<float>(f * u.x() / proj),
                sy = static_cast<float>(f * u.y() / proj),
                sz = static_cast<float>(f * u.z() / proj);
    const float *wx = vec(m_w, s, 0), *wy = vec(m_w, s, 1), *wz = vec(m_w, s, 2);
    for (int k = 0; k < m_bins; ++k) value[k] = sx * wx[k] + sy * wy[k] + sz * wz[k];
  } else {
    const float* bs = &m_node_b(s, 0);
    for (int k = 0; k < m_bins; ++k) value[k] = f * bs[k];
  }
}

void LinkTransport::receive(int n, const float* factor, const Eigen::Vector3d& u,
                            const float* value, float* const in[3]) {
  if (factor) {
    m_classes->receive(n, factor, value);
    return;
  }
  // Patch k of the receiver gets n_k . I: power A_n * value, shared by projected area.
  const double scale = m_tree.node(n).area / projected(n, -u, true);
  for (int c = 0; c < 3; ++c) {
    const float s = static_cast<float>(-u[c] * scale);
    for (int k = 0; k < m_bins; ++k) in[c][k] += s * value[k];
  }
}

void LinkTransport::class_factors_of(int n, long long l, long long& at,
                                     const float*& source_factor,
                                     const float*& receiver_factor) const {
  const unsigned char ends = m_class_ends.empty() ? 0 : m_class_ends[l];
  source_factor = receiver_factor = nullptr;
  if (ends & kSourceEnd) {
    source_factor = &m_factors[at];
    at += m_classes->classes(m_links.source[l]);
  }
  if (ends & kReceiverEnd) {
    receiver_factor = &m_factors[at];
    at += m_classes->classes(n);
  }
}

std::vector<float> LinkTransport::shown_radiosity(const RowMatrix& b) {
  pull(b);
  std::vector<float> out(m_links.source.size(), 0.0f);
  const int nodes = m_tree.node_count();
  tbb::parallel_for(tbb::blocked_range<int>(0, nodes, 256), [&](const tbb::blocked_range<int>& r) {
    std::vector<float> value(m_bins);
    for (int n = r.begin(); n != r.end(); ++n) {
      long long at = m_links.class_offsets.empty() ? 0 : m_links.class_offsets[n];
      for (long long l = m_links.offsets[n]; l < m_links.offsets[n + 1]; ++l) {
        const float *source_factor, *receiver_factor;
        class_factors_of(n, l, at, source_factor, receiver_factor);  // advances at for every link
        if (m_tree.node(m_links.source[l]).leaf()) continue;  // a patch: nothing to weight
        radiate(m_links.source[l], source_factor, m_links.direction[l].cast<double>(), 1.0f,
                value.data());
        double sum = 0.0;
        for (int k = 0; k < m_bins; ++k) sum += static_cast<double>(m_width[k]) * value[k];
        out[l] = static_cast<float>(sum);
      }
    }
  });
  return out;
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
      if (m_classes->holds(n)) m_classes->clear(n);
      long long at = m_links.class_offsets.empty() ? 0 : m_links.class_offsets[n];
      // The linear push needs, per flat inner receiver, the gradient of its links' bin-summed
      // irradiance: O(1) per link from the sources' bin sums.
      if (m_gradient_push && recv.flat && !recv.leaf()) {
        m_own_gradient[n] = links_gradient(n, m_node_bsum);
      }
      for (long long l = m_links.offsets[n]; l < m_links.offsets[n + 1]; ++l) {
        const int s = m_links.source[l];
        const float f = m_links.factor[l];
        const bool flat_s = m_tree.node(s).flat;
        if (flat_s && recv.flat) {  // flat to flat, most links: one fused pass
          axpy(hn, f, &m_node_b(s, 0), m_bins);
          continue;
        }
        const float *source_factor, *receiver_factor;
        class_factors_of(n, l, at, source_factor, receiver_factor);
        const Eigen::Vector3d u = m_links.direction[l].cast<double>();
        radiate(s, source_factor, u, f, value.data());
        if (recv.flat) {
          for (int k = 0; k < m_bins; ++k) hn[k] += value[k];
        } else {
          receive(n, receiver_factor, u, value.data(), in);
          if (receiver_factor && m_gradient_push) class_gradients(n, s, f, receiver_factor);
        }
      }
    }
  });
}

void LinkTransport::push(RowMatrix& h) {
  // Per node, the gradient (W m^-3) of the bin-summed irradiance its parent pushed down.
  std::vector<Eigen::Vector3d> inherited;
  if (m_gradient_push) inherited.assign(m_tree.node_count(), Eigen::Vector3d::Zero());
  for (int n = 0; n < m_tree.node_count(); ++n) {
    const ClusterNode& node = m_tree.node(n);
    if (node.leaf()) {
      h.row(node.patch) = m_node_h.row(n);
      continue;
    }
    const float* hp = &m_node_h(n, 0);
    // Linear push of a flat node: child c gets the node's irradiance times
    // 1 + G . (centroid_c - centroid_n) / T (T its bin sum, G the gradient of its links and of
    // what it inherited); the area-weighted centroids make the children's power sum to the
    // node's.
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
    double total = 0.0;
    if (m_gradient_push && node.flat) {
      for (int k = 0; k < m_bins; ++k) total += static_cast<double>(m_width[k]) * hp[k];
      gradient = m_own_gradient[n] + inherited[n];
    }
    // Clamped at 0 where the linear field would turn negative, then rescaled so that the
    // children's power is the node's exactly.
    double factor[2] = {1.0, 1.0};
    if (total > 0.0 || !m_open.empty()) {
      double power = 0.0;
      for (int side = 0; side < 2; ++side) {
        const ClusterNode& cn = m_tree.node(node.child[side]);
        if (total > 0.0) {
          factor[side] = std::max(0.0, 1.0 + gradient.dot(cn.centroid - node.centroid) / total);
          inherited[node.child[side]] = gradient;
        }
        if (!m_open.empty()) factor[side] *= m_open[node.child[side]];
        power += cn.area * factor[side];
      }
      for (double& f : factor) f = power > 0.0 ? f * node.area / power : 1.0;
    }
    float* const hc[2] = {&m_node_h(node.child[0], 0), &m_node_h(node.child[1], 0)};
    for (int side = 0; side < 2; ++side) {
      const float scale = static_cast<float>(factor[side]);
      for (int k = 0; k < m_bins; ++k) hc[side][k] += scale * hp[k];
      if (m_vec[n] >= 0) push_vector(n, node.child[side], hc[side]);
    }
    if (m_classes->holds(n)) {
      Eigen::Vector3d* const down[2] = {
          m_gradient_push ? &inherited[node.child[0]] : nullptr,
          m_gradient_push ? &inherited[node.child[1]] : nullptr};
      const std::span<const float> widths =
          m_gradient_push ? std::span<const float>(m_width) : std::span<const float>{};
      m_classes->push(n, widths, hc, down);
    }
  }
}

// A vector node's irradiance vector to child c: n_c . I for a flat child (times its open
// fraction), the vector itself for a non-flat one.
void LinkTransport::push_vector(int n, int child, float* hc) {
  const float* const ip[3] = {vec(m_i, n, 0), vec(m_i, n, 1), vec(m_i, n, 2)};
  const ClusterNode& cn = m_tree.node(child);
  for (int c = 0; c < 3; ++c) {
    if (m_vec[child] >= 0) {
      float* ic = vec(m_i, child, c);
      for (int k = 0; k < m_bins; ++k) ic[k] += ip[c][k];
    } else {
      const float s = static_cast<float>(cn.axis[c] * (m_open.empty() ? 1.0 : m_open[child]));
      for (int k = 0; k < m_bins; ++k) hc[k] += s * ip[c][k];
    }
  }
}

}  // namespace relrad
