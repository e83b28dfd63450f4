// Observer worldlines in the scene frame S, camera orientation along them, and frame schedules.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <vector>

#include "view/camera.hpp"
#include "view/observer_frame.hpp"

namespace relrad {

/// Where and how fast the observer is at one instant of its worldline, in S.
struct WorldlineState {
  double tau_s = 0.0;  ///< observer's proper time, s (0 at the worldline's start)
  double t_s = 0.0;    ///< scene time, s
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();  ///< velocity, units of c, |beta| < 1
  double gamma = 1.0;
  /// Direction the observer is about to move in: beta's direction, or, when at rest, the
  /// direction it accelerates or next moves in (zero if it never moves). Used to orient cameras.
  Eigen::Vector3d heading = Eigen::Vector3d::Zero();
};

/// A worldline whose description is invalid (|beta| >= 1, times not increasing, ...). The
/// message names the offending item; readers turn it into a diagnostic.
class WorldlineError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A timelike worldline in S, parametrised by proper time tau >= 0 (tau = 0 at its start
/// event) or by scene time t >= t_start. Three kinds:
///  - uniform: x(t) = x0 + beta c (t - t0), tau = (t - t0) / gamma;
///  - hyperbolic: constant proper acceleration a (m s^-2) along a unit direction n, starting
///    with velocity beta0 n (beta0 in (-1, 1), negative = moving against n); with rapidities
///    phi(tau) = phi0 + a tau / c, phi0 = atanh(beta0):
///      t = t0 + (c / a)(sinh phi - sinh phi0),  x = x0 + n (c^2 / a)(cosh phi - cosh phi0);
///  - keyframes: events (t_i, x_i) joined by straight segments of constant velocity (the
///    velocity jumps at the keyframes); every segment must have |beta| < 1.
class Worldline {
 public:
  enum class Kind { Uniform, Hyperbolic, Keyframes };

  /// start: the event at tau = 0; beta: |beta| < 1.
  static Worldline uniform(const Event& start, const Eigen::Vector3d& beta);
  /// direction: non-zero (normalised here); acceleration_m_s2 > 0; initial_beta in (-1, 1).
  static Worldline hyperbolic(const Event& start, const Eigen::Vector3d& direction,
                              double acceleration_m_s2, double initial_beta = 0.0);
  /// At least two keyframes with strictly increasing times. Throws WorldlineError naming the
  /// keyframe index ("keyframe 3: ...") otherwise or when a segment is not slower than light.
  static Worldline keyframes(const std::vector<Event>& keys);

  Kind kind() const { return m_kind; }
  const Event& start() const { return m_start; }
  /// Scene time at which the path ends (keyframes: the last key), +infinity otherwise.
  double end_time_s() const;
  /// Proper time at the end (keyframes), +infinity otherwise.
  double end_proper_time_s() const;

  /// The state at proper time tau_s (>= 0; keyframes: <= end_proper_time_s()).
  WorldlineState at_proper_time(double tau_s) const;
  /// The state at scene time t_s (>= start time; keyframes: <= end_time_s()).
  WorldlineState at_scene_time(double t_s) const;

 private:
  WorldlineState keyframe_state(size_t segment, double t_s) const;

  Kind m_kind = Kind::Uniform;
  Event m_start;
  Eigen::Vector3d m_beta = Eigen::Vector3d::Zero();        // uniform
  Eigen::Vector3d m_direction = Eigen::Vector3d::UnitZ();  // hyperbolic
  double m_acceleration = 0.0, m_rapidity0 = 0.0;          // hyperbolic, m s^-2 and 1
  std::vector<Event> m_keys;                               // keyframes
  std::vector<double> m_key_tau;                           // proper time at each key
};

/// Frames at equal steps of proper time (default) or of scene time, from the start of the
/// worldline: frame k of count is at k * duration / (count - 1) after the start (both ends
/// included; a single frame is at the start).
struct FrameSchedule {
  enum class Step { ProperTime, SceneTime };
  Step step = Step::ProperTime;
  int count = 1;
  double duration_s = 0.0;  ///< in the chosen time, s; >= 0
};

/// The observer states of every frame. Throws WorldlineError if the schedule runs past the end
/// of a keyframed path or is malformed (count < 1, negative duration).
std::vector<WorldlineState> frame_states(const Worldline& worldline, const FrameSchedule& schedule);

/// How the camera points along the path. Directions are in the observer frame S' (axes of the
/// pure boost from S, so parallel to S's axes); look_at_m is a scene point in S.
struct CameraOrientation {
  enum class Mode { Velocity, Fixed, LookAt };
  Mode mode = Mode::Velocity;
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();  ///< Fixed, and Velocity when never moving
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d look_at_m = Eigen::Vector3d::Zero();  ///< LookAt
};

/// The camera of one frame: base's optics (fov, size, spp, seed) with the state's event and
/// velocity and the orientation's forward/up. Velocity mode looks along state.heading, which in
/// S' is the same vector (a pure boost leaves its own axis alone).
CameraSpec frame_camera(const WorldlineState& state, const CameraOrientation& orientation,
                        const CameraSpec& base);

}  // namespace relrad
