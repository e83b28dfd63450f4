#include "view/lorentz.hpp"

#include <cmath>
#include <stdexcept>

namespace relrad {

namespace {

const Eigen::Matrix4d& minkowski_metric() {
  static const Eigen::Matrix4d eta = Eigen::Vector4d(1.0, -1.0, -1.0, -1.0).asDiagonal();
  return eta;
}

}  // namespace

double lorentz_gamma(const Eigen::Vector3d& beta) {
  const double b2 = beta.squaredNorm();
  if (!(b2 < 1.0)) throw std::invalid_argument("lorentz_gamma: |beta| must be < 1");
  return 1.0 / std::sqrt(1.0 - b2);
}

Eigen::Vector3d add_velocities(const Eigen::Vector3d& u1, const Eigen::Vector3d& u2) {
  const double g1 = lorentz_gamma(u1);
  lorentz_gamma(u2);  // validates |u2| < 1
  // u2 is measured along S1's axes; S1's axes are boosted from S's, so the parallel part of u2
  // is not contracted and the perpendicular part is divided by gamma_1 (time dilation).
  const double dot = u1.dot(u2);
  return (u1 + u2 / g1 + (g1 / (1.0 + g1)) * dot * u1) / (1.0 + dot);
}

LorentzTransform LorentzTransform::boost(const Eigen::Vector3d& beta) {
  const double g = lorentz_gamma(beta);
  const double b2 = beta.squaredNorm();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = g;
  m.block<1, 3>(0, 1) = -g * beta.transpose();
  m.block<3, 1>(1, 0) = -g * beta;
  if (b2 > 0.0) {
    // (gamma - 1) / b^2 = gamma^2 / (gamma + 1) avoids the cancellation of gamma - 1 at small b.
    m.block<3, 3>(1, 1) += (g * g / (g + 1.0)) * beta * beta.transpose();
  }
  return LorentzTransform(m);
}

LorentzTransform LorentzTransform::rotation(const Eigen::Matrix3d& r) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(1, 1) = r;
  return LorentzTransform(m);
}

LorentzTransform LorentzTransform::inverse() const {
  const Eigen::Matrix4d& eta = minkowski_metric();
  return LorentzTransform(eta * m_matrix.transpose() * eta);
}

Eigen::Vector3d LorentzTransform::velocity() const {
  // The target origin's worldline (tau, 0) maps back to u = L^-1 (1, 0, 0, 0), a 4-velocity;
  // L^-1 e0 = eta L^T eta e0 = (L00, -L01, -L02, -L03).
  const Eigen::Vector4d u(m_matrix(0, 0), -m_matrix(0, 1), -m_matrix(0, 2), -m_matrix(0, 3));
  return u.tail<3>() / u(0);
}

void LorentzTransform::decompose(Eigen::Vector3d& beta, Eigen::Matrix3d& r) const {
  if (!(m_matrix(0, 0) > 0.0)) {
    throw std::invalid_argument("LorentzTransform::decompose: not orthochronous");
  }
  beta = velocity();
  const Eigen::Matrix4d rest = m_matrix * boost(beta).inverse().matrix();
  r = rest.block<3, 3>(1, 1);
}

bool LorentzTransform::is_lorentz(double tolerance) const {
  const Eigen::Matrix4d& eta = minkowski_metric();
  return (m_matrix.transpose() * eta * m_matrix - eta).cwiseAbs().maxCoeff() <= tolerance;
}

}  // namespace relrad
