// sRGB -> smooth reflectance (Jakob and Hanika 2019): the sigmoid of a quadratic polynomial whose
// three coefficients are fitted by Levenberg-Marquardt so that the reflectance's white-balanced
// colour under the equal-energy illuminant E is the requested linear sRGB triple.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "radiosity/cie.hpp"
#include "radiosity/spectrum.hpp"

namespace relrad {

namespace {

/// Jakob-Hanika sigmoid S(x) = 1/2 + x / (2 sqrt(1 + x^2)) and its derivative.
double sigmoid(double x) { return 0.5 + x / (2.0 * std::sqrt(1.0 + x * x)); }
double sigmoid_derivative(double x) { return 0.5 / std::pow(1.0 + x * x, 1.5); }
/// S^-1(v) for v in (0, 1).
double sigmoid_inverse(double v) { return (v - 0.5) / std::sqrt(v * (1.0 - v)); }

/// colour(s) = (M_xyz->srgb XYZ_E(s)) ./ (M_xyz->srgb XYZ_E(1)) as a linear map of the samples
/// of s at the CIE quadrature nodes: colour(s) = sum_n a_n s(lambda_n), a_n in 1/channel-white.
struct ColourMap {
  std::vector<double> t;           // (lambda - 360) / 470 at each node
  std::vector<Eigen::Vector3d> a;  // white-balanced sRGB weight of each node

  ColourMap() {
    const auto& nodes = cie_quadrature();
    Eigen::Vector3d white_xyz = Eigen::Vector3d::Zero();
    for (const CieNode& n : nodes) white_xyz += n.weight;
    const Eigen::Vector3d white = xyz_to_linear_srgb(white_xyz);
    for (const CieNode& n : nodes) {
      t.push_back((n.nm - 360.0) / 470.0);
      a.push_back(xyz_to_linear_srgb(n.weight).cwiseQuotient(white));
    }
  }

  /// Colour of the sigmoid spectrum with coefficients c, and optionally its Jacobian.
  Eigen::Vector3d colour(const Eigen::Vector3d& c, Eigen::Matrix3d* jacobian) const {
    Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
    if (jacobian) jacobian->setZero();
    for (size_t n = 0; n < t.size(); ++n) {
      const double p = (c[0] * t[n] + c[1]) * t[n] + c[2];
      rgb += sigmoid(p) * a[n];
      if (jacobian) {
        const double d = sigmoid_derivative(p);
        jacobian->col(0) += d * t[n] * t[n] * a[n];
        jacobian->col(1) += d * t[n] * a[n];
        jacobian->col(2) += d * a[n];
      }
    }
    return rgb;
  }
};

/// Levenberg-Marquardt from c towards target; returns the residual's max norm at the result.
double levenberg_marquardt(const ColourMap& map, const Eigen::Vector3d& target,
                           Eigen::Vector3d& c) {
  Eigen::Matrix3d j;
  Eigen::Vector3d r = map.colour(c, &j) - target;
  double cost = r.squaredNorm(), mu = 1e-3;
  for (int it = 0; it < 200 && r.lpNorm<Eigen::Infinity>() > 1e-13; ++it) {
    const Eigen::Matrix3d jtj = j.transpose() * j;
    Eigen::Matrix3d damped = jtj;
    damped.diagonal() += mu * jtj.diagonal().cwiseMax(1e-12);
    const Eigen::Vector3d step = damped.ldlt().solve(-j.transpose() * r);
    if (!step.allFinite()) break;
    Eigen::Matrix3d j_new;
    const Eigen::Vector3d c_new = c + step;
    const Eigen::Vector3d r_new = map.colour(c_new, &j_new) - target;
    if (r_new.squaredNorm() < cost) {
      c = c_new;
      r = r_new;
      j = j_new;
      cost = r.squaredNorm();
      mu = std::max(mu / 3.0, 1e-12);
    } else {
      mu *= 4.0;
      if (mu > 1e12) break;
    }
  }
  return r.lpNorm<Eigen::Infinity>();
}

}  // namespace

Spectrum Spectrum::srgb(double r, double g, double b, Extension extension) {
  // Out-of-range input is the caller's error (io checks); clamp so that the fit stays bounded.
  auto clamp01 = [](double v) { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0; };
  const Eigen::Vector3d target(clamp01(r), clamp01(g), clamp01(b));
  const double mean = target.mean();
  // Start from the grey of the same mean: colour(constant v) = (v, v, v) exactly.
  Eigen::Vector3d c(0.0, 0.0, sigmoid_inverse(std::clamp(mean, 1e-6, 1.0 - 1e-6)));
  if (!(target[0] == target[1] && target[1] == target[2])) {
    static const ColourMap map;
    // Continuation from the grey towards the target, as Jakob and Hanika walk their table
    // outwards from the centre: each step starts next to its solution.
    const int steps = 16;
    const Eigen::Vector3d grey = Eigen::Vector3d::Constant(std::clamp(mean, 1e-3, 1.0 - 1e-3));
    for (int k = 1; k <= steps; ++k)
      levenberg_marquardt(map, grey + (target - grey) * (static_cast<double>(k) / steps), c);
  }
  return srgb_from_coefficients({c[0], c[1], c[2]}, {target[0], target[1], target[2]}, extension);
}

Spectrum Spectrum::srgb_from_coefficients(std::array<double, 3> c, std::array<double, 3> rgb,
                                          Extension extension) {
  Spectrum s;
  s.m_kind = Kind::Srgb;
  s.m_extension = extension;
  s.m_coeff = c;
  s.m_rgb = rgb;
  return s;
}

}  // namespace relrad
