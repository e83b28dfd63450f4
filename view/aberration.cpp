#include "view/aberration.hpp"

#include "view/lorentz.hpp"

namespace relrad {

Aberration::Aberration(const Eigen::Vector3d& beta) : m_beta(beta) {
  m_gamma = lorentz_gamma(beta);
  m_speed = beta.norm();
  if (m_speed > 0.0) m_axis = beta / m_speed;
  m_gamma_minus_1 = m_speed * m_speed * m_gamma * m_gamma / (m_gamma + 1.0);
}

Eigen::Vector3d Aberration::transform(const Eigen::Vector3d& k, double signed_speed) const {
  if (m_speed == 0.0) return k;
  // 4-momentum (1, k) boosted by signed_speed * n: energy gamma (1 - s k.n) > 0, momentum
  // k + ((gamma - 1) k.n - gamma s) n. The unit direction is momentum / energy, which is the
  // normalised momentum: one square root, no division by the energy (a third of camera cost).
  const double kn = k.dot(m_axis);
  const Eigen::Vector3d p = k + (m_gamma_minus_1 * kn - m_gamma * signed_speed) * m_axis;
  return p.normalized();
}

Eigen::Vector3d Aberration::propagation_to_observer(const Eigen::Vector3d& k) const {
  return transform(k, m_speed);
}

Eigen::Vector3d Aberration::propagation_to_scene(const Eigen::Vector3d& k_observer) const {
  return transform(k_observer, -m_speed);
}

}  // namespace relrad
