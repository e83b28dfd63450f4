// Worldlines, frame schedules and camera orientation along them (view/worldline.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "view/worldline.hpp"

namespace relrad {
namespace {

constexpr double c = speed_of_light;

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(Worldline, UniformFramesAtEqualProperTime) {
  const Event start{1e-9, Eigen::Vector3d(0.1, 0.2, -0.8)};
  const Eigen::Vector3d beta(0.3, 0.0, 0.6);
  const double gamma = 1.0 / std::sqrt(1.0 - beta.squaredNorm());
  const Worldline w = Worldline::uniform(start, beta);
  FrameSchedule s{FrameSchedule::Step::ProperTime, 11, 5e-9};
  const auto frames = frame_states(w, s);
  ASSERT_EQ(frames.size(), 11u);
  for (int k = 0; k < 11; ++k) {
    const double tau = 5e-9 * k / 10;
    const double t = gamma * tau;  // scene time elapsed, so tau_k = t_k / gamma
    const Eigen::Vector3d x = start.x_m + beta * c * t;
    // 1e-14: a few roundings of products of order-1 numbers.
    EXPECT_NEAR(frames[k].tau_s, tau, 1e-14 * 5e-9);
    EXPECT_NEAR(frames[k].t_s - start.t_s, t, 1e-14 * 5e-9);
    EXPECT_LT((frames[k].position_m - x).norm(), 1e-14 * (1.0 + x.norm()));
    EXPECT_NEAR(frames[k].gamma, gamma, 1e-15);
    EXPECT_LT((frames[k].beta - beta).norm(), 1e-16);
  }
}

TEST(Worldline, UniformFramesAtEqualSceneTime) {
  const Event start{0.0, Eigen::Vector3d(0, 0, 0)};
  const Eigen::Vector3d beta(0.0, -0.8, 0.0);
  const Worldline w = Worldline::uniform(start, beta);
  const auto frames = frame_states(w, {FrameSchedule::Step::SceneTime, 5, 4e-9});
  for (int k = 0; k < 5; ++k) {
    const double t = 1e-9 * k;
    EXPECT_NEAR(frames[k].t_s, t, 1e-24);
    EXPECT_NEAR(frames[k].tau_s, t * 0.6, 1e-24);  // gamma = 5/3 at 0.8c
    EXPECT_NEAR(frames[k].position_m.y(), -0.8 * c * t, 1e-15);
  }
}

TEST(Worldline, HyperbolicFromRestMatchesClosedForm) {
  const double a = 3e16;  // m s^-2: c / a = 1e-8 s, so tau = 3e-8 s reaches c tanh(3)
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2) / 3.0;
  // Starting at the origin: displacements down to 1e-26 m are compared at 1e-9 relative, which
  // an offset start point's own rounding (1e-16 m) would swamp.
  const Event start{0.0, Eigen::Vector3d::Zero()};
  const Worldline w = Worldline::hyperbolic(start, Eigen::Vector3d(1, 2, 2), a);
  for (double tau : {1e-15, 1e-12, 1e-10, 1e-9, 1e-8, 3e-8}) {
    const WorldlineState s = w.at_proper_time(tau);
    const double x = (c * c / a) * (std::cosh(a * tau / c) - 1.0);
    const double t = (c / a) * std::sinh(a * tau / c);
    // 1e-9 relative (the bound). Below a tau / c = 1e-2 the closed form's cosh - 1
    // itself loses 1e-16 / phi^2 to cancellation, so there the reference is its Taylor series
    // (truncation ~phi^6 / 20160 relative, < 1e-15).
    const double phi = a * tau / c;
    const double x_ref =
        phi < 1e-2 ? c * c / a * (phi * phi / 2 + std::pow(phi, 4) / 24 + std::pow(phi, 6) / 720)
                   : x;
    EXPECT_LT(relative((s.position_m - start.x_m).dot(n), x_ref), 1e-9) << tau;
    EXPECT_LT(((s.position_m - start.x_m) - (s.position_m - start.x_m).dot(n) * n).norm(),
              1e-12 * x_ref);
    EXPECT_LT(relative(s.t_s, t), 1e-9) << tau;
    EXPECT_LT(relative(s.beta.norm(), std::tanh(phi)), 1e-12);
    EXPECT_LT(relative(s.gamma, std::cosh(phi)), 1e-12);
  }
}

TEST(Worldline, HyperbolicWithInitialVelocityIsALaterPartOfTheRestOne) {
  // Starting at rapidity phi0 is the from-rest worldline from its proper time phi0 c / a on.
  const double a = 1e16, beta0 = 0.5, phi0 = std::atanh(beta0);
  const Eigen::Vector3d n(0, 0, 1);
  const Worldline rest = Worldline::hyperbolic(Event{}, n, a);
  const double tau0 = phi0 * c / a;
  const WorldlineState s0 = rest.at_proper_time(tau0);
  const Worldline moving = Worldline::hyperbolic(Event{s0.t_s, s0.position_m}, n, a, beta0);
  for (double dtau : {0.0, 1e-9, 1e-8, 5e-8}) {
    const WorldlineState m = moving.at_proper_time(dtau), r = rest.at_proper_time(tau0 + dtau);
    // 1e-12 relative: both are sums of a few rounded hyperbolic functions.
    EXPECT_LT(relative(m.t_s, r.t_s), 1e-12);
    EXPECT_LT((m.position_m - r.position_m).norm(), 1e-12 * r.position_m.norm());
    EXPECT_LT((m.beta - r.beta).norm(), 1e-12);
  }
}

TEST(Worldline, HyperbolicDeceleratesThroughRest) {
  // Moving against the acceleration: it stops at tau = atanh(0.6) c / a and comes back.
  const double a = 1e16;
  const Worldline w = Worldline::hyperbolic(Event{}, Eigen::Vector3d(1, 0, 0), a, -0.6);
  const double tau_stop = std::atanh(0.6) * c / a;
  EXPECT_LT(w.at_proper_time(tau_stop).beta.norm(), 1e-12);
  EXPECT_LT(w.at_proper_time(0.5 * tau_stop).beta.x(), 0.0);
  EXPECT_GT(w.at_proper_time(1.5 * tau_stop).beta.x(), 0.0);
  EXPECT_EQ(w.at_proper_time(0.5 * tau_stop).heading, Eigen::Vector3d(-1, 0, 0));
  EXPECT_EQ(w.at_proper_time(tau_stop).heading, Eigen::Vector3d(1, 0, 0));
  // Scene time and proper time invert each other.
  for (double tau : {0.1 * tau_stop, tau_stop, 3 * tau_stop}) {
    const WorldlineState s = w.at_proper_time(tau);
    EXPECT_LT(relative(w.at_scene_time(s.t_s).tau_s, tau), 1e-12);
  }
}

TEST(Worldline, HyperbolicProperTimeIsTheIntegralOfOneOverGamma) {
  // tau(t) = integral dt / gamma(t), by Simpson's rule on 2000 intervals (error ~1e-13 here).
  const double a = 2e16;
  const Worldline w = Worldline::hyperbolic(Event{}, Eigen::Vector3d(0, 1, 0), a, 0.2);
  const double t_end = 5e-8;  // s: about 3 c / a, up to gamma ~ 3
  const int n = 2000;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double weight = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    sum += weight / w.at_scene_time(t_end * i / n).gamma;
  }
  EXPECT_LT(relative(sum * t_end / (3 * n), w.at_scene_time(t_end).tau_s), 1e-10);
}

TEST(Worldline, KeyframesArePiecewiseUniform) {
  const std::vector<Event> keys{
      {0.0, {0, 0, 0}}, {1e-9, {0, 0, 0.15}}, {3e-9, {0.24, 0, 0.15}}, {4e-9, {0.24, 0, 0.15}}};
  const Worldline w = Worldline::keyframes(keys);
  const double b1 = 0.15 / (c * 1e-9), b2 = 0.24 / (c * 2e-9);
  const double tau1 = 1e-9 * std::sqrt(1 - b1 * b1), tau2 = tau1 + 2e-9 * std::sqrt(1 - b2 * b2);
  EXPECT_LT(relative(w.end_proper_time_s(), tau2 + 1e-9), 1e-14);
  const WorldlineState mid = w.at_scene_time(2e-9);
  EXPECT_LT((mid.position_m - Eigen::Vector3d(0.12, 0, 0.15)).norm(), 1e-15);
  EXPECT_LT((mid.beta - Eigen::Vector3d(b2, 0, 0)).norm(), 1e-15);
  EXPECT_LT(relative(mid.tau_s, tau1 + 1e-9 * std::sqrt(1 - b2 * b2)), 1e-14);
  const WorldlineState back = w.at_proper_time(mid.tau_s);
  EXPECT_LT(relative(back.t_s, 2e-9), 1e-14);
  // Resting on the last segment, the camera keeps the last direction of motion.
  EXPECT_EQ(w.at_scene_time(3.5e-9).heading, Eigen::Vector3d(1, 0, 0));
  // The default schedule covers the whole path, ends included.
  const auto frames = frame_states(w, {FrameSchedule::Step::SceneTime, 9, 4e-9});
  EXPECT_LT((frames.back().position_m - keys.back().x_m).norm(), 1e-15);
  EXPECT_THROW(frame_states(w, {FrameSchedule::Step::SceneTime, 9, 5e-9}), WorldlineError);
}

TEST(Worldline, RejectsFasterThanLightAndBackwardTime) {
  EXPECT_THROW(Worldline::uniform(Event{}, Eigen::Vector3d(0.8, 0.6, 0.0)), WorldlineError);
  EXPECT_THROW(Worldline::keyframes({{0.0, {0, 0, 0}}, {1e-9, {0, 0, 0.31}}}), WorldlineError);
  EXPECT_THROW(Worldline::keyframes({{1e-9, {0, 0, 0}}, {1e-9, {0, 0, 0.1}}}), WorldlineError);
  EXPECT_THROW(Worldline::hyperbolic(Event{}, Eigen::Vector3d::Zero(), 1.0), WorldlineError);
  EXPECT_THROW(Worldline::hyperbolic(Event{}, Eigen::Vector3d::UnitX(), 1.0, 1.0), WorldlineError);
}

TEST(Worldline, CameraOrientationModes) {
  const Worldline w = Worldline::uniform(Event{}, Eigen::Vector3d(0.5, 0, 0));
  const WorldlineState s = w.at_proper_time(1e-9);
  CameraSpec base;
  base.width = 64;
  CameraOrientation o;  // velocity
  const Camera along(frame_camera(s, o, base));
  EXPECT_LT((along.forward() - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  EXPECT_EQ(along.width(), 64);
  EXPECT_EQ(along.spec().position_m, s.position_m);
  o.mode = CameraOrientation::Mode::Fixed;
  o.forward = Eigen::Vector3d(0, 0, -1);
  EXPECT_LT((Camera(frame_camera(s, o, base)).forward() - o.forward).norm(), 1e-15);
  o.mode = CameraOrientation::Mode::LookAt;
  o.look_at_m = s.position_m + Eigen::Vector3d(0, 0, 1);
  // The point straight to the side in S is seen aberrated forward: cos theta' = beta.
  const Camera look(frame_camera(s, o, base));
  EXPECT_NEAR(look.forward().x(), 0.5, 1e-15);
}

}  // namespace
}  // namespace relrad
