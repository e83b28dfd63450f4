#include "view/observer_frame.hpp"

namespace relrad {

namespace {

// Events travel as (ct, x) in metres so that both halves of the 4-vector share a unit.
Eigen::Vector4d to_4(const Event& e) {
  Eigen::Vector4d v;
  v << speed_of_light * e.t_s, e.x_m;
  return v;
}

Event from_4(const Eigen::Vector4d& v) { return Event{v(0) / speed_of_light, v.tail<3>()}; }

}  // namespace

ObserverFrame::ObserverFrame(const Eigen::Vector3d& beta, const Event& origin,
                             double proper_time_s)
    : m_beta(beta),
      m_gamma(lorentz_gamma(beta)),
      m_origin(origin),
      m_proper_time_s(proper_time_s),
      m_boost(LorentzTransform::boost(beta)),
      m_unboost(m_boost.inverse()) {}

Event ObserverFrame::to_observer(const Event& scene) const {
  Event e = from_4(m_boost(to_4(scene) - to_4(m_origin)));
  e.t_s += m_proper_time_s;
  return e;
}

Event ObserverFrame::to_scene(const Event& observer) const {
  Event shifted = observer;
  shifted.t_s -= m_proper_time_s;
  return from_4(m_unboost(to_4(shifted)) + to_4(m_origin));
}

Event ObserverFrame::worldline(double tau_s) const {
  const double dtau = tau_s - m_proper_time_s;
  return Event{m_origin.t_s + m_gamma * dtau,
               m_origin.x_m + m_gamma * speed_of_light * dtau * m_beta};
}

}  // namespace relrad
