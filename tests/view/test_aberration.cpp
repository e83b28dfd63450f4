// Aberration of light and the Doppler factor (Weiskopf et al. 1999, Eq. 4-6, 13).
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "view/aberration.hpp"

namespace relrad {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
// Direction round trips and exact identities: a few ulps of O(gamma) quantities.
constexpr double dir_tol = 1e-12;

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / deg;
}

TEST(Aberration, CheckValuesAtPointEight) {
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, 2.0, -2.0).normalized();
  const Aberration ab(0.8 * n);
  // Looking along v: photons travel against v.
  EXPECT_NEAR(ab.doppler_from_scene(-n), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(ab.doppler_for_view(n), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(ab.doppler_for_view(-n), 3.0, 1e-14);
  // Viewing 60 deg off the motion in S' (k' at 120 deg from v): no shift.
  const Eigen::Vector3d side = n.unitOrthogonal();
  const Eigen::Vector3d view60 = std::cos(60 * deg) * n + std::sin(60 * deg) * side;
  EXPECT_NEAR(ab.doppler_for_view(view60), 1.0, 1e-15);
  EXPECT_NEAR(ab.doppler_from_scene(ab.propagation_to_scene(-view60)), 1.0, 1e-14);
  // 90 deg off the motion in S appears at atan(3/4) = 36.87 deg (forward-crowded).
  const Eigen::Vector3d seen = ab.view_to_observer(side);
  EXPECT_NEAR(angle_deg(seen, n), std::atan2(3.0, 4.0) / deg, 1e-12);
  EXPECT_NEAR(angle_deg(seen, n), 36.87, 0.005);
  // Straight ahead and straight behind are fixed points.
  EXPECT_LT((ab.view_to_observer(n) - n).norm(), dir_tol);
  EXPECT_LT((ab.view_to_observer(-n) + n).norm(), dir_tol);
}

TEST(Aberration, VectorFormMatchesEquationFourAndKeepsAzimuth) {
  std::mt19937 rng(4);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d n = random_unit(rng), k = random_unit(rng);
    const double b = std::uniform_real_distribution<double>(0.0, 0.99)(rng);
    const Aberration ab(b * n);
    const Eigen::Vector3d kp = ab.propagation_to_observer(k);
    const double c = k.dot(n);
    EXPECT_NEAR(kp.dot(n), (c - b) / (1.0 - b * c), dir_tol);
    EXPECT_NEAR(kp.norm(), 1.0, 1e-15);
    // Same azimuth: the components perpendicular to n are parallel.
    const Eigen::Vector3d perp = k - c * n, perp_p = kp - kp.dot(n) * n;
    if (perp.norm() > 1e-6) {
      EXPECT_GT(perp.normalized().dot(perp_p.normalized()), 1.0 - 1e-12);
    }
    // Eq. 6 both ways.
    EXPECT_NEAR(ab.doppler_from_scene(k), ab.doppler_from_observer(kp),
                dir_tol * ab.doppler_from_scene(k));
  }
}

TEST(Aberration, RoundTripsAndViewingHelpers) {
  std::mt19937 rng(5);
  for (int i = 0; i < 500; ++i) {
    const double b = std::uniform_real_distribution<double>(0.0, 0.99)(rng);
    const Aberration ab(b * random_unit(rng));
    const Eigen::Vector3d k = random_unit(rng);
    EXPECT_LT((ab.propagation_to_scene(ab.propagation_to_observer(k)) - k).norm(), dir_tol);
    EXPECT_LT((ab.propagation_to_observer(ab.propagation_to_scene(k)) - k).norm(), dir_tol);
    EXPECT_LT((ab.view_to_scene(ab.view_to_observer(k)) - k).norm(), dir_tol);
    EXPECT_LT((ab.view_to_scene(k) + ab.propagation_to_scene(-k)).norm(), dir_tol);
    EXPECT_NEAR(ab.doppler_for_view(k), ab.doppler_from_observer(-k), 1e-15 * ab.gamma());
  }
}

TEST(Aberration, SolidAngleRatioIsDopplerSquared) {
  // Eq. 13: dOmega' / dOmega = d cos(theta') / d cos(theta) = D^2 (azimuth is unchanged).
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const Aberration ab(0.7 * n);
  for (double c : {-0.9, -0.3, 0.0, 0.4, 0.8}) {
    const double h = 1e-5;
    auto cos_p = [&](double cc) {
      return ab.propagation_to_observer(Eigen::Vector3d(std::sqrt(1 - cc * cc), 0.0, cc)).z();
    };
    const double ratio = (cos_p(c + h) - cos_p(c - h)) / (2 * h);
    const double d = ab.doppler_from_scene(Eigen::Vector3d(std::sqrt(1 - c * c), 0.0, c));
    // Central difference: error O(h^2 f''') ~ 1e-9 here, plus rounding 1e-16 / h ~ 1e-11.
    EXPECT_NEAR(ratio, d * d, 1e-8 * d * d);
  }
}

TEST(Aberration, AtRestEverythingIsIdentity) {
  const Aberration ab;
  const Eigen::Vector3d k = Eigen::Vector3d(0.3, -0.4, 0.5).normalized();
  EXPECT_EQ(ab.propagation_to_observer(k), k);
  EXPECT_EQ(ab.view_to_scene(k), k);
  EXPECT_EQ(ab.doppler_from_scene(k), 1.0);
  EXPECT_EQ(Aberration(Eigen::Vector3d::Zero()).doppler_for_view(k), 1.0);
}

}  // namespace
}  // namespace relrad
