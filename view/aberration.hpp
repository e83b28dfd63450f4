// Aberration of light and the Doppler factor between the scene frame S and an observer frame S'.
#pragma once

#include <Eigen/Core>

namespace relrad {

/// Photon directions and Doppler factors for an observer moving with velocity beta through S
/// (units of c, |beta| < 1; S' axes are those of the pure boost). Two kinds of unit vector:
/// k, the propagation direction of the photon (from the source toward the eye), and
/// d = -k, the viewing direction (from the eye toward the source), which cameras deal in.
/// The transformation is that of the photon 4-momentum (1, k), so no angles are formed:
///   k' = (k + ((gamma - 1)(k.n) - gamma b) n) / (gamma (1 - beta.k)),  n = beta / b,
/// which is Eq. 4-5 of Weiskopf et al. 1999 with the azimuth about n kept.
/// Doppler factor (Eq. 6): D = lambda' / lambda = 1 / (gamma (1 - beta.k)) = gamma (1 + beta.k').
class Aberration {
 public:
  /// The observer at rest in S: every transformation is the identity, D = 1.
  Aberration() = default;
  explicit Aberration(const Eigen::Vector3d& beta);

  const Eigen::Vector3d& beta() const { return m_beta; }
  double speed() const { return m_speed; }
  double gamma() const { return m_gamma; }

  /// Propagation direction S -> S' (k unit, result unit).
  Eigen::Vector3d propagation_to_observer(const Eigen::Vector3d& k) const;
  /// Propagation direction S' -> S.
  Eigen::Vector3d propagation_to_scene(const Eigen::Vector3d& k_observer) const;
  /// Viewing direction S -> S': the direction in which the observer sees what S sees along d.
  Eigen::Vector3d view_to_observer(const Eigen::Vector3d& d) const {
    return -propagation_to_observer(-d);
  }
  /// Viewing direction S' -> S: the scene-frame ray to trace for a camera direction d'.
  Eigen::Vector3d view_to_scene(const Eigen::Vector3d& d_observer) const {
    return -propagation_to_scene(-d_observer);
  }

  /// D from the scene-frame propagation direction k.
  double doppler_from_scene(const Eigen::Vector3d& k) const {
    return 1.0 / (m_gamma * (1.0 - m_beta.dot(k)));
  }
  /// D from the observer-frame propagation direction k'.
  double doppler_from_observer(const Eigen::Vector3d& k_observer) const {
    return m_gamma * (1.0 + m_beta.dot(k_observer));
  }
  /// D for an observer-frame viewing direction d' (k' = -d'): what a camera pixel needs.
  double doppler_for_view(const Eigen::Vector3d& d_observer) const {
    return m_gamma * (1.0 - m_beta.dot(d_observer));
  }

 private:
  /// The shared formula: boosting (1, k) by velocity beta_signed and normalising.
  Eigen::Vector3d transform(const Eigen::Vector3d& k, double signed_speed) const;

  Eigen::Vector3d m_beta = Eigen::Vector3d::Zero();
  Eigen::Vector3d m_axis = Eigen::Vector3d::UnitZ();  // n = beta / |beta| (arbitrary at rest)
  double m_speed = 0.0;
  double m_gamma = 1.0;
  double m_gamma_minus_1 = 0.0;  // formed without cancellation: b^2 gamma^2 / (gamma + 1)
};

}  // namespace relrad
