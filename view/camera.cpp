#include "view/camera.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "mesh/geometric_range.hpp"

namespace relrad {

namespace {

const CameraSpec& validated(const CameraSpec& spec) {
  if (!(spec.vertical_fov_deg > 0.0 && spec.vertical_fov_deg < 180.0)) {
    throw std::invalid_argument("Camera: vertical_fov_deg must be in (0, 180)");
  }
  if (spec.width < 1 || spec.height < 1) throw std::invalid_argument("Camera: empty film");
  if (spec.samples_per_pixel < 1) throw std::invalid_argument("Camera: samples_per_pixel < 1");
  if (!(spec.beta.squaredNorm() < 1.0)) throw std::invalid_argument("Camera: |beta| >= 1");
  // Rays start at the position (Embree, single precision): the geometric range's last guard.
  if (const std::string why = point_range_problem(spec.position_m); !why.empty())
    throw std::invalid_argument("Camera: position " + why);
  if (spec.look_at_m)
    if (const std::string why = point_range_problem(*spec.look_at_m); !why.empty())
      throw std::invalid_argument("Camera: look_at_m " + why);
  return spec;
}

}  // namespace

Camera::Camera(const CameraSpec& spec)
    : m_spec(validated(spec)),
      m_frame(spec.beta, Event{spec.time_s, spec.position_m}),
      m_aberration(spec.beta),
      m_sampler(spec.samples_per_pixel, spec.seed) {
  Eigen::Vector3d forward = spec.forward;
  if (spec.look_at_m) {
    const Eigen::Vector3d to_target = *spec.look_at_m - spec.position_m;
    if (to_target.norm() == 0.0) throw std::invalid_argument("Camera: look_at_m == position_m");
    forward = m_aberration.view_to_observer(to_target.normalized());
  }
  if (forward.norm() == 0.0) throw std::invalid_argument("Camera: zero forward direction");
  m_forward = forward.normalized();
  const Eigen::Vector3d up = spec.up - spec.up.dot(m_forward) * m_forward;
  // 1e-9 of the up hint's length: below that its orthogonal part is rounding noise.
  if (!(up.norm() > 1e-9 * spec.up.norm())) {
    throw std::invalid_argument("Camera: up is zero or parallel to the forward direction");
  }
  m_up = up.normalized();
  m_right = m_forward.cross(m_up);
  m_tan_half_fov = std::tan(0.5 * spec.vertical_fov_deg * std::numbers::pi / 180.0);
}

Eigen::Vector3d Camera::direction(double film_x, double film_y) const {
  const double scale = 2.0 * m_tan_half_fov / m_spec.height;  // image-plane units per pixel
  const double sx = (film_x - 0.5 * m_spec.width) * scale;
  const double sy = (0.5 * m_spec.height - film_y) * scale;
  return (m_forward + sx * m_right + sy * m_up).normalized();
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& direction_observer) const {
  const double depth = direction_observer.dot(m_forward);
  if (!(depth > 0.0)) return std::nullopt;
  const double scale = 2.0 * m_tan_half_fov / m_spec.height;
  const double sx = direction_observer.dot(m_right) / depth;
  const double sy = direction_observer.dot(m_up) / depth;
  return Eigen::Vector2d(0.5 * m_spec.width + sx / scale, 0.5 * m_spec.height - sy / scale);
}

CameraRay Camera::ray(double film_x, double film_y) const {
  CameraRay r;
  r.film = Eigen::Vector2d(film_x, film_y);
  r.direction_observer = direction(film_x, film_y);
  r.direction_scene = m_aberration.view_to_scene(r.direction_observer);
  r.doppler = m_aberration.doppler_for_view(r.direction_observer);
  return r;
}

CameraRay Camera::sample(int px, int py, int sample) const {
  if (px < 0 || px >= m_spec.width || py < 0 || py >= m_spec.height) {
    throw std::out_of_range("Camera::sample: pixel outside the film");
  }
  const std::uint64_t pixel =
      static_cast<std::uint64_t>(py) * static_cast<std::uint64_t>(m_spec.width) + px;
  const Eigen::Vector2d offset = m_sampler.offset(pixel, sample);
  return ray(px + offset.x(), py + offset.y());
}

}  // namespace relrad
