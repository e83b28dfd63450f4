// Lorentz transformations of events and 4-vectors between the scene frame S and moving frames.
#pragma once

#include <Eigen/Core>

namespace relrad {

/// Speed of light in vacuum, m/s (exact by the SI definition of the metre).
inline constexpr double speed_of_light = 299792458.0;

/// Lorentz factor 1 / sqrt(1 - |beta|^2) of a velocity beta in units of c; |beta| < 1.
double lorentz_gamma(const Eigen::Vector3d& beta);

/// Einstein velocity addition, units of c: the velocity in S of a frame S2 that moves with u2
/// (components in S1's boosted axes) relative to a frame S1 moving with u1 relative to S.
/// Equals the velocity of LorentzTransform::boost(u2) * LorentzTransform::boost(u1).
Eigen::Vector3d add_velocities(const Eigen::Vector3d& u1, const Eigen::Vector3d& u2);

/// A homogeneous Lorentz transformation acting on 4-vectors (ct, x, y, z) (events in metres, or
/// 4-momenta in any unit), as a 4x4 matrix L with L^T eta L = eta, eta = diag(1, -1, -1, -1).
/// Composition is matrix product: (a * b) applies b first. Boosts do not form a group: the
/// product of non-collinear boosts is a boost times a (Wigner) rotation, see decompose().
class LorentzTransform {
 public:
  /// The identity.
  LorentzTransform() : m_matrix(Eigen::Matrix4d::Identity()) {}
  /// Any matrix; the caller vouches that it is a Lorentz transformation (see is_lorentz()).
  explicit LorentzTransform(const Eigen::Matrix4d& m) : m_matrix(m) {}

  /// Pure boost from S to the frame S' that moves with velocity beta (units of c, |beta| < 1,
  /// components in S) and whose spatial axes are parallel to S's as seen by either frame.
  /// Origins coincide: the event (0, 0) of S is the event (0, 0) of S'.
  static LorentzTransform boost(const Eigen::Vector3d& beta);
  /// Spatial rotation (r orthonormal with det +1): x' = r x, t' = t.
  static LorentzTransform rotation(const Eigen::Matrix3d& r);

  const Eigen::Matrix4d& matrix() const { return m_matrix; }
  /// Apply to a 4-vector (ct, x, y, z).
  Eigen::Vector4d operator()(const Eigen::Vector4d& v) const { return m_matrix * v; }
  /// Composition: (*this) after first.
  LorentzTransform operator*(const LorentzTransform& first) const {
    return LorentzTransform(m_matrix * first.m_matrix);
  }
  /// The inverse, eta L^T eta: exact for a Lorentz matrix, no general inversion needed.
  LorentzTransform inverse() const;

  /// Velocity (units of c, components in the source frame) of the target frame's spatial origin.
  Eigen::Vector3d velocity() const;
  /// Write this = rotation(r) * boost(beta), with beta = velocity(); r is the Wigner rotation
  /// for a product of boosts. Requires an orthochronous transformation (L00 > 0).
  void decompose(Eigen::Vector3d& beta, Eigen::Matrix3d& r) const;
  /// max |L^T eta L - eta| <= tolerance.
  bool is_lorentz(double tolerance) const;

 private:
  Eigen::Matrix4d m_matrix;
};

}  // namespace relrad
