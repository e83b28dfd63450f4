#include "radiosity/link_oracle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/cluster_tree.hpp"
#include "radiosity/hierarchy.hpp"

namespace relrad {

namespace {

// Largest and smallest n . p over the box, m.
double support_max(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& n) {
  return n.dot(box.center()) + n.cwiseAbs().dot(0.5 * box.sizes());
}
double support_min(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& n) {
  return n.dot(box.center()) - n.cwiseAbs().dot(0.5 * box.sizes());
}

// cos and sin of alpha = x.cone + spread, spread the half-angle of the cone holding every
// direction from a point of x to a point of y (asin((r_x + r_y) / d), pi/2 when the spheres
// overlap). Sum formulas instead of acos/asin/cos: the oracle runs on every visited pair.
struct ConeSum {
  double c, s;
};
ConeSum cone_plus_spread(const ClusterNode& x, const ClusterNode& y, double d) {
  const double r = x.radius + y.radius;
  const double ss = d > r ? r / d : 1.0, cs = std::sqrt(std::max(0.0, 1.0 - ss * ss));
  return {x.cos_cone * cs - x.sin_cone * ss, x.sin_cone * cs + x.cos_cone * ss};
}

// Largest cosine between a normal of x and a direction from x to y: cos(clamp(phi - alpha, 0,
// pi/2)) with cos(phi) = x.axis . u, alpha in [0, 3 pi/2] (cone <= pi, spread <= pi/2).
double cos_bound(const ClusterNode& x, const ClusterNode& y, const Eigen::Vector3d& u, double d) {
  const double cp = std::clamp(x.axis.dot(u), -1.0, 1.0), sp = std::sqrt(1.0 - cp * cp);
  const ConeSum a = cone_plus_spread(x, y, d);
  // phi <= alpha: alpha >= pi (sin < 0, or sin = 0 with cos < 0), else compare cosines.
  if (a.s < 0.0 || (a.s == 0.0 && a.c < 0.0) || cp >= a.c) return 1.0;
  return std::max(0.0, cp * a.c + sp * a.s);  // cos(phi - alpha), phi - alpha in (0, pi]
}

}  // namespace

Facing facing(const ClusterNode& x, const ClusterNode& y) {
  if (x.flat) {
    // Relative tolerance: points of y on x's own plane (a shared edge) count as in front.
    const double tol = 1e-9 * (x.radius + y.radius);
    const double lo = support_min(y.box, x.axis) - support_max(x.box, x.axis);
    const double hi = support_max(y.box, x.axis) - support_min(x.box, x.axis);
    if (lo >= -tol) return hi > tol ? Facing::front : Facing::back;
    return hi <= tol ? Facing::back : Facing::mixed;
  }
  const Eigen::Vector3d to = y.center - x.center;
  const double d = to.norm();
  if (d <= x.radius + y.radius) return Facing::mixed;
  // phi + alpha < pi/2 (front) or phi - alpha > pi/2 (back) need alpha < pi/2 (cos > 0);
  // then they read cos(phi) > cos(pi/2 - alpha) = sin(alpha), cos(phi) < -sin(alpha).
  const double cp = std::clamp(x.axis.dot(to / d), -1.0, 1.0);
  const ConeSum a = cone_plus_spread(x, y, d);
  if (a.c <= 0.0) return Facing::mixed;
  if (cp > a.s) return Facing::front;
  if (cp < -a.s) return Facing::back;
  return Facing::mixed;
}

LinkOracle::LinkOracle(const ClusterTree& tree, const LinkOptions& options)
    : m_tree(tree), m_opt(options) {}

double LinkOracle::estimate(int n) const {
  if (!m_opt.node_radiosity.empty()) return m_opt.node_radiosity[n];
  return m_tree.node(n).max_emission + m_opt.b_ambient;
}

double LinkOracle::spread_weight(int receiver) const {
  return m_opt.node_spread.empty() ? 1.0 : 1.0 + m_opt.spread_factor * m_opt.node_spread[receiver];
}

double LinkOracle::area_weight(const ClusterNode& receiver) const {
  if (!(m_opt.receiver_area_m2 > 0.0) || receiver.area >= m_opt.receiver_area_m2) return 1.0;
  return std::sqrt(receiver.area / m_opt.receiver_area_m2);
}

double LinkOracle::form_factor_bound(const ClusterNode& x, const ClusterNode& y) {
  const Eigen::Vector3d to = y.center - x.center;
  const double d = to.norm();
  const double gap = d - x.radius - y.radius;
  if (gap <= 0.0) return 1.0;
  const Eigen::Vector3d u = to / d;
  // Projected area of y toward x: at most its area times the cosine bound, and at most the
  // cross-section of its bounding sphere (m^2).
  const double projected =
      std::min(y.area * cos_bound(y, x, -u, d), std::numbers::pi * y.radius * y.radius);
  return std::min(1.0, cos_bound(x, y, u, d) * projected / (std::numbers::pi * gap * gap));
}

PairAction LinkOracle::split_larger(const ClusterNode& a, const ClusterNode& b) const {
  if (b.leaf()) return PairAction::split_a;
  if (a.leaf()) return PairAction::split_b;
  return a.radius >= b.radius ? PairAction::split_a : PairAction::split_b;
}

PairAction LinkOracle::classify(int ia, int ib) const {
  const ClusterNode& a = m_tree.node(ia);
  if (ia == ib) return a.flat ? PairAction::drop : PairAction::split_self;
  const ClusterNode& b = m_tree.node(ib);
  const Facing fa = facing(a, b), fb = facing(b, a);
  if (fa == Facing::back || fb == Facing::back) return PairAction::drop;
  // A non-flat node of many normals radiates and receives through its vector area: every
  // patch must face. A classed one shares the link among its normal classes by the link's rays.
  const bool must_a = !a.flat && !a.classed && fa == Facing::mixed,
             must_b = !b.flat && !b.classed && fb == Facing::mixed;
  if (must_a && must_b) return a.radius >= b.radius ? PairAction::split_a : PairAction::split_b;
  if (must_a) return PairAction::split_a;
  if (must_b) return PairAction::split_b;
  if (a.leaf() && b.leaf()) return PairAction::link;
  const double d = (a.center - b.center).norm();
  const double gap = d - a.radius - b.radius;
  if (gap > 0.0 && error(a, ia, b, ib, d) <= m_opt.epsilon * m_opt.b_reference)
    return PairAction::link;
  return split_larger(a, b);
}

PairAction LinkOracle::split_action(int ia, int ib) const {
  return split_larger(m_tree.node(ia), m_tree.node(ib));
}

double LinkOracle::pair_error(int ia, int ib) const {
  const ClusterNode& a = m_tree.node(ia);
  const ClusterNode& b = m_tree.node(ib);
  return error(a, ia, b, ib, (a.center - b.center).norm());
}

double LinkOracle::error(const ClusterNode& a, int ia, const ClusterNode& b, int ib,
                         double d) const {
  // Error of a link ~ its transport times the relative variation of the kernel over the two
  // nodes, about 2 (r_a + r_b) / d for the 1 / d^2 falloff (Holzschuch-Sillion style).
  const double variation =
      m_opt.variation_weighted ? std::min(1.0, 2.0 * (a.radius + b.radius) / d) : 1.0;
  const double from_b = b.max_emission > 0.0 ? m_opt.emitter_factor : 1.0,
               from_a = a.max_emission > 0.0 ? m_opt.emitter_factor : 1.0;
  const double err_a = form_factor_bound(a, b) * estimate(ib) * a.max_reflectance * variation *
                       area_weight(a) * from_b;
  const double err_b = form_factor_bound(b, a) * estimate(ia) * b.max_reflectance * variation *
                       area_weight(b) * from_a;
  return std::max(err_a * spread_weight(ia), err_b * spread_weight(ib));
}

}  // namespace relrad
