#include "view/worldline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace relrad {

namespace {

/// gamma: passed when known more accurately than from beta (hyperbolic: cosh phi); else 0.
WorldlineState moving_state(double tau, double t, const Eigen::Vector3d& x,
                            const Eigen::Vector3d& beta, const Eigen::Vector3d& rest_heading,
                            double gamma = 0.0) {
  WorldlineState s;
  s.tau_s = tau;
  s.t_s = t;
  s.position_m = x;
  s.beta = beta;
  s.gamma = gamma > 0.0 ? gamma : lorentz_gamma(beta);
  const double speed = beta.norm();
  s.heading = speed > 0.0 ? Eigen::Vector3d(beta / speed) : rest_heading;
  return s;
}

void check_finite(const Event& e, const std::string& what) {
  if (!std::isfinite(e.t_s) || !e.x_m.allFinite()) throw WorldlineError(what + ": not finite");
}

}  // namespace

Worldline Worldline::uniform(const Event& start, const Eigen::Vector3d& beta) {
  check_finite(start, "start");
  if (!beta.allFinite() || !(beta.norm() < 1.0))
    throw WorldlineError("beta: |beta| must be < 1 (the speed of light is 1)");
  Worldline w;
  w.m_kind = Kind::Uniform;
  w.m_start = start;
  w.m_beta = beta;
  return w;
}

Worldline Worldline::hyperbolic(const Event& start, const Eigen::Vector3d& direction,
                                double acceleration_m_s2, double initial_beta) {
  check_finite(start, "start");
  if (!direction.allFinite() || !(direction.norm() > 0.0))
    throw WorldlineError("direction: must be a finite non-zero vector");
  if (!(acceleration_m_s2 > 0.0) || !std::isfinite(acceleration_m_s2))
    throw WorldlineError("acceleration: must be > 0 m s^-2");
  if (!(std::abs(initial_beta) < 1.0)) throw WorldlineError("initial_beta: must be in (-1, 1)");
  Worldline w;
  w.m_kind = Kind::Hyperbolic;
  w.m_start = start;
  w.m_direction = direction.normalized();
  w.m_acceleration = acceleration_m_s2;
  w.m_rapidity0 = std::atanh(initial_beta);
  return w;
}

Worldline Worldline::keyframes(const std::vector<Event>& keys) {
  if (keys.size() < 2) throw WorldlineError("keyframes: at least two are needed");
  Worldline w;
  w.m_kind = Kind::Keyframes;
  w.m_keys = keys;
  w.m_key_tau.assign(1, 0.0);
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string name = "keyframe " + std::to_string(i);
    check_finite(keys[i], name);
    if (i == 0) continue;
    const double dt = keys[i].t_s - keys[i - 1].t_s;
    if (!(dt > 0.0)) throw WorldlineError(name + ": time must be later than the previous one");
    const double speed = (keys[i].x_m - keys[i - 1].x_m).norm() / (speed_of_light * dt);
    if (!(speed < 1.0))
      throw WorldlineError(name + ": reaching it from keyframe " + std::to_string(i - 1) +
                           " needs |beta| = " + std::to_string(speed) + " >= 1");
    w.m_key_tau.push_back(w.m_key_tau.back() + dt * std::sqrt((1.0 - speed) * (1.0 + speed)));
  }
  w.m_start = keys.front();
  return w;
}

double Worldline::end_time_s() const {
  return m_kind == Kind::Keyframes ? m_keys.back().t_s : std::numeric_limits<double>::infinity();
}

double Worldline::end_proper_time_s() const {
  return m_kind == Kind::Keyframes ? m_key_tau.back() : std::numeric_limits<double>::infinity();
}

WorldlineState Worldline::keyframe_state(size_t segment, double t_s) const {
  const Event& a = m_keys[segment];
  const Event& b = m_keys[segment + 1];
  const double dt = b.t_s - a.t_s;
  const Eigen::Vector3d beta = (b.x_m - a.x_m) / (speed_of_light * dt);
  // At rest on this segment: head where the path next (or else last) moves.
  Eigen::Vector3d heading = Eigen::Vector3d::Zero();
  for (size_t k = segment + 1; k + 1 < m_keys.size() && heading.isZero(); ++k)
    heading = (m_keys[k + 1].x_m - m_keys[k].x_m).normalized();
  for (size_t k = segment; k-- > 0 && heading.isZero();)
    heading = (m_keys[k + 1].x_m - m_keys[k].x_m).normalized();
  const double f = (t_s - a.t_s) / dt;
  const Eigen::Vector3d x = a.x_m + f * (b.x_m - a.x_m);
  const double gamma = lorentz_gamma(beta);
  return moving_state(m_key_tau[segment] + (t_s - a.t_s) / gamma, t_s, x, beta, heading);
}

WorldlineState Worldline::at_proper_time(double tau) const {
  switch (m_kind) {
    case Kind::Uniform: {
      const double gamma = lorentz_gamma(m_beta);
      const double dt = gamma * tau;
      return moving_state(tau, m_start.t_s + dt, m_start.x_m + speed_of_light * dt * m_beta, m_beta,
                          Eigen::Vector3d::Zero());
    }
    case Kind::Hyperbolic: {
      const double c = speed_of_light;
      const double dphi = m_acceleration * tau / c;
      const double phi = m_rapidity0 + dphi;
      // Differences of sinh and cosh as products: exact to rounding for small a tau / c, where
      // cosh phi - cosh phi0 would cancel.
      const double mean = m_rapidity0 + 0.5 * dphi, half = std::sinh(0.5 * dphi);
      const double dt = (c / m_acceleration) * 2.0 * std::cosh(mean) * half;
      const double dx = (c * c / m_acceleration) * 2.0 * std::sinh(mean) * half;
      return moving_state(tau, m_start.t_s + dt, m_start.x_m + dx * m_direction,
                          std::tanh(phi) * m_direction, m_direction, std::cosh(phi));
    }
    case Kind::Keyframes: {
      if (!(tau >= 0.0 && tau <= m_key_tau.back()))
        throw WorldlineError("proper time " + std::to_string(tau) + " s is outside the path");
      size_t seg = std::upper_bound(m_key_tau.begin(), m_key_tau.end(), tau) - m_key_tau.begin();
      seg = std::min(seg == 0 ? 0 : seg - 1, m_keys.size() - 2);
      const double speed = ((m_keys[seg + 1].x_m - m_keys[seg].x_m) /
                            (speed_of_light * (m_keys[seg + 1].t_s - m_keys[seg].t_s)))
                               .norm();
      const double gamma = 1.0 / std::sqrt((1.0 - speed) * (1.0 + speed));
      WorldlineState s = keyframe_state(seg, m_keys[seg].t_s + gamma * (tau - m_key_tau[seg]));
      s.tau_s = tau;
      return s;
    }
  }
  return {};
}

WorldlineState Worldline::at_scene_time(double t) const {
  const double dt = t - m_start.t_s;
  if (!(dt >= 0.0)) throw WorldlineError("scene time before the start of the path");
  switch (m_kind) {
    case Kind::Uniform: {
      WorldlineState s = at_proper_time(dt / lorentz_gamma(m_beta));
      s.t_s = t;
      s.position_m = m_start.x_m + speed_of_light * dt * m_beta;
      return s;
    }
    case Kind::Hyperbolic: {
      // sinh phi = sinh phi0 + a dt / c.
      const double c = speed_of_light;
      const double phi = std::asinh(std::sinh(m_rapidity0) + m_acceleration * dt / c);
      WorldlineState s = at_proper_time((phi - m_rapidity0) * c / m_acceleration);
      s.t_s = t;
      return s;
    }
    case Kind::Keyframes: {
      if (!(t <= m_keys.back().t_s))
        throw WorldlineError("scene time " + std::to_string(t) + " s is after the last keyframe");
      size_t seg = 0;
      while (seg + 2 < m_keys.size() && t >= m_keys[seg + 1].t_s) ++seg;
      return keyframe_state(seg, t);
    }
  }
  return {};
}

std::vector<WorldlineState> frame_states(const Worldline& worldline, const FrameSchedule& s) {
  if (s.count < 1) throw WorldlineError("frames: count must be >= 1");
  if (!(s.duration_s >= 0.0) || !std::isfinite(s.duration_s))
    throw WorldlineError("frames: duration must be finite and >= 0 s");
  const bool proper = s.step == FrameSchedule::Step::ProperTime;
  const double end =
      proper ? worldline.end_proper_time_s() : worldline.end_time_s() - worldline.start().t_s;
  // A relative 1e-12 of slack: the duration is often the path's own end, recomputed.
  if (s.duration_s > end * (1.0 + 1e-12))
    throw WorldlineError("frames: duration " + std::to_string(s.duration_s) +
                         " s runs past the end of the path (" + std::to_string(end) + " s)");
  std::vector<WorldlineState> states;
  states.reserve(s.count);
  for (int k = 0; k < s.count; ++k) {
    const double offset = s.count == 1 ? 0.0 : std::min(end, s.duration_s * k / (s.count - 1));
    states.push_back(proper ? worldline.at_proper_time(offset)
                            : worldline.at_scene_time(worldline.start().t_s + offset));
  }
  return states;
}

CameraSpec frame_camera(const WorldlineState& state, const CameraOrientation& o,
                        const CameraSpec& base) {
  CameraSpec spec = base;
  spec.position_m = state.position_m;
  spec.time_s = state.t_s;
  spec.beta = state.beta;
  spec.up = o.up;
  spec.look_at_m.reset();
  switch (o.mode) {
    case CameraOrientation::Mode::Velocity:
      spec.forward = state.heading.isZero() ? o.forward : state.heading;
      break;
    case CameraOrientation::Mode::Fixed:
      spec.forward = o.forward;
      break;
    case CameraOrientation::Mode::LookAt:
      spec.look_at_m = o.look_at_m;
      break;
  }
  return spec;
}

}  // namespace relrad
