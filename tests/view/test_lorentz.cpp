// Lorentz boosts, their composition (velocity addition, Wigner rotation) and event transforms.
#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "view/lorentz.hpp"
#include "view/observer_frame.hpp"

namespace relrad {
namespace {

// Entries of the matrices are O(gamma^2) <= ~50 here; 1e-12 allows a few hundred ulps of that.
constexpr double matrix_tol = 1e-12;

Eigen::Vector3d random_beta(std::mt19937& rng, double max_speed) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, max_speed);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized() * uniform(rng);
}

double max_abs_diff(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

TEST(Lorentz, GammaMatchesDefinitionAndRejectsLuminalSpeeds) {
  EXPECT_NEAR(lorentz_gamma(Eigen::Vector3d(0.6, 0.0, 0.0)), 1.25, 1e-15);
  EXPECT_NEAR(lorentz_gamma(Eigen::Vector3d(0.0, 0.48, 0.64)), 1.0 / 0.6, 1e-14);
  EXPECT_THROW(lorentz_gamma(Eigen::Vector3d(1.0, 0.0, 0.0)), std::invalid_argument);
}

TEST(Lorentz, BoostTimesOppositeBoostIsIdentity) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d b = random_beta(rng, 0.99);
    const LorentzTransform l = LorentzTransform::boost(b);
    EXPECT_LT(max_abs_diff((l * LorentzTransform::boost(-b)).matrix(), Eigen::Matrix4d::Identity()),
              matrix_tol);
    EXPECT_LT(max_abs_diff(l.inverse().matrix(), LorentzTransform::boost(-b).matrix()), matrix_tol);
    EXPECT_TRUE(l.is_lorentz(matrix_tol));
    EXPECT_LT((l.velocity() - b).norm(), 1e-14);
  }
}

TEST(Lorentz, CollinearBoostsComposeByVelocityAddition) {
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  for (double b1 : {0.1, 0.5, 0.9}) {
    for (double b2 : {-0.7, 0.3, 0.95}) {
      const LorentzTransform both = LorentzTransform::boost(b2 * n) * LorentzTransform::boost(b1 * n);
      const LorentzTransform expected = LorentzTransform::boost((b1 + b2) / (1.0 + b1 * b2) * n);
      EXPECT_LT(max_abs_diff(both.matrix(), expected.matrix()), matrix_tol) << b1 << " " << b2;
    }
  }
}

TEST(Lorentz, NonCollinearBoostsGiveEinsteinSumAndWignerRotation) {
  std::mt19937 rng(2);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d u1 = random_beta(rng, 0.95), u2 = random_beta(rng, 0.95);
    const LorentzTransform both = LorentzTransform::boost(u2) * LorentzTransform::boost(u1);
    EXPECT_TRUE(both.is_lorentz(matrix_tol));
    EXPECT_LT((both.velocity() - add_velocities(u1, u2)).norm(), 1e-12);
    Eigen::Vector3d beta;
    Eigen::Matrix3d r;
    both.decompose(beta, r);
    EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    const LorentzTransform rebuilt = LorentzTransform::rotation(r) * LorentzTransform::boost(beta);
    EXPECT_LT(max_abs_diff(rebuilt.matrix(), both.matrix()), matrix_tol);
  }
  // Perpendicular boosts: the Wigner angle obeys cos w = (g1 + g2) / (1 + g1 g2), and the
  // product is not a pure boost.
  const Eigen::Vector3d u1(0.8, 0.0, 0.0), u2(0.0, 0.6, 0.0);
  const double g1 = lorentz_gamma(u1), g2 = lorentz_gamma(u2);
  Eigen::Vector3d beta;
  Eigen::Matrix3d r;
  (LorentzTransform::boost(u2) * LorentzTransform::boost(u1)).decompose(beta, r);
  const double angle = Eigen::AngleAxisd(r).angle();
  EXPECT_NEAR(std::cos(angle), (g1 + g2) / (1.0 + g1 * g2), 1e-12);
  EXPECT_GT(angle, 0.1);
}

TEST(ObserverFrame, WorldlineIsSpatialOriginAndProperTime) {
  const Eigen::Vector3d beta(0.3, -0.5, 0.6);
  const Event origin{2.0, Eigen::Vector3d(10.0, -3.0, 7.0)};
  const ObserverFrame frame(beta, origin, 5.0);
  for (double tau : {-4.0, 5.0, 12.5}) {
    const Event e = frame.to_observer(frame.worldline(tau));
    EXPECT_NEAR(e.t_s, tau, 1e-12);
    // Positions reach c |dtau| ~ 3e9 m; 1e-5 m is ~1e-15 of that (rounding of the inputs).
    EXPECT_LT(e.x_m.norm(), 1e-5);
  }
}

TEST(ObserverFrame, RoundTripAndTimeDilationAndSimultaneity) {
  const Eigen::Vector3d beta(0.6, 0.0, 0.0);
  const ObserverFrame frame(beta, Event{0.0, Eigen::Vector3d::Zero()});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const Event e{u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e8};
    const Event back = frame.to_scene(frame.to_observer(e));
    EXPECT_NEAR(back.t_s, e.t_s, 1e-15);
    EXPECT_LT((back.x_m - e.x_m).norm(), 1e-7);  // 1e-15 of 1e8 m
  }
  // A clock at rest in S ticks slow in S': dt' = gamma dt.
  const double g = lorentz_gamma(beta);
  const Event a = frame.to_observer(Event{0.0, Eigen::Vector3d::Zero()});
  const Event b = frame.to_observer(Event{1.0, Eigen::Vector3d::Zero()});
  EXPECT_NEAR(b.t_s - a.t_s, g, 1e-14);
  // Events simultaneous in S, 1 m apart along v, are not simultaneous in S':
  // t' = -gamma beta x / c, x' = gamma x.
  const Event c = frame.to_observer(Event{0.0, Eigen::Vector3d(1.0, 0.0, 0.0)});
  EXPECT_NEAR(c.t_s, -g * 0.6 / speed_of_light, 1e-24);
  EXPECT_NEAR(c.x_m.x(), g, 1e-15);
}

}  // namespace
}  // namespace relrad
