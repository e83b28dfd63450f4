// The rest frame S' of an observer moving uniformly through the scene frame S.
#pragma once

#include <Eigen/Core>

#include "view/lorentz.hpp"

namespace relrad {

/// An event: time in s and position in m, in one frame.
struct Event {
  double t_s = 0.0;
  Eigen::Vector3d x_m = Eigen::Vector3d::Zero();
};

/// Inertial rest frame S' of an observer with velocity beta (units of c, in S). S' has its
/// spatial origin on the observer and its time equal to the observer's proper time: the event
/// `origin` of S (where the observer is when its clock reads proper_time_s) is
/// (proper_time_s, 0) in S'. Spatial axes are those of the pure boost (no rotation).
class ObserverFrame {
 public:
  /// At rest at the origin of S, clock reading 0 at t = 0.
  ObserverFrame() = default;
  /// beta: |beta| < 1; origin: an event on the observer's worldline, in S; proper_time_s: the
  /// observer's clock at that event.
  ObserverFrame(const Eigen::Vector3d& beta, const Event& origin, double proper_time_s = 0.0);

  const Eigen::Vector3d& beta() const { return m_beta; }
  double gamma() const { return m_gamma; }
  const Event& origin() const { return m_origin; }
  double proper_time_s() const { return m_proper_time_s; }
  /// The homogeneous part, S -> S' (acting on (ct, x) differences).
  const LorentzTransform& boost() const { return m_boost; }

  /// S -> S' coordinates of an event.
  Event to_observer(const Event& scene) const;
  /// S' -> S coordinates of an event.
  Event to_scene(const Event& observer) const;
  /// Where the observer is, in S, when its clock reads tau_s.
  Event worldline(double tau_s) const;

 private:
  Eigen::Vector3d m_beta = Eigen::Vector3d::Zero();
  double m_gamma = 1.0;
  Event m_origin;
  double m_proper_time_s = 0.0;
  LorentzTransform m_boost;
  LorentzTransform m_unboost;
};

}  // namespace relrad
