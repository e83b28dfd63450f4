#include "view/camera.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "mesh/geometric_range.hpp"

namespace relrad {

namespace {

/// The unnormalised S' forward direction of spec (spec.beta must be < 1).
Eigen::Vector3d spec_forward(const CameraSpec& spec, const Aberration& aberration) {
  if (!spec.look_at_m) return spec.forward;
  return aberration.view_to_observer((*spec.look_at_m - spec.position_m).normalized());
}

/// Whether up has a part orthogonal to the unit forward; 1e-9 of the up hint's length: below
/// that its orthogonal part is rounding noise.
bool up_usable(const Eigen::Vector3d& up, const Eigen::Vector3d& forward) {
  return (up - up.dot(forward) * forward).norm() > 1e-9 * up.norm();
}

const CameraSpec& validated(const CameraSpec& spec) {
  if (const auto problem = camera_spec_problem(spec))
    throw std::invalid_argument("Camera: " + problem->field + ": " + problem->reason);
  // Rays start at the position (Embree, single precision): the geometric range's last guard.
  if (const std::string why = point_range_problem(spec.position_m); !why.empty())
    throw std::invalid_argument("Camera: position " + why);
  if (spec.look_at_m)
    if (const std::string why = point_range_problem(*spec.look_at_m); !why.empty())
      throw std::invalid_argument("Camera: look_at_m " + why);
  return spec;
}

}  // namespace

std::optional<CameraSpecProblem> camera_spec_problem(const CameraSpec& spec) {
  if (!(spec.vertical_fov_deg > 0.0 && spec.vertical_fov_deg < 180.0))
    return CameraSpecProblem{"vertical_fov_deg", "must be in (0, 180) degrees"};
  if (spec.width < 1 || spec.height < 1) return CameraSpecProblem{"film", "empty film"};
  if (spec.samples_per_pixel < 1) return CameraSpecProblem{"samples_per_pixel", "must be >= 1"};
  if (!spec.beta.allFinite() || !(spec.beta.squaredNorm() < 1.0))
    return CameraSpecProblem{"beta", "|beta| must be < 1 (the speed of light is 1)"};
  if (!spec.position_m.allFinite() || !spec.forward.allFinite() || !spec.up.allFinite() ||
      (spec.look_at_m && !spec.look_at_m->allFinite()))
    return CameraSpecProblem{"position_m", "position and directions must be finite"};
  if (spec.look_at_m && !((*spec.look_at_m - spec.position_m).norm() > 0.0))
    return CameraSpecProblem{"look_at_m", "the point looked at must differ from the position"};
  const Eigen::Vector3d forward = spec_forward(spec, Aberration(spec.beta));
  if (!(forward.norm() > 0.0) || !forward.allFinite())
    return CameraSpecProblem{"forward", "the forward direction must not be zero"};
  if (!(spec.up.norm() > 0.0)) return CameraSpecProblem{"up", "the up direction must not be zero"};
  if (!up_usable(spec.up, forward.normalized()))
    return CameraSpecProblem{"up", "the up direction must not be parallel to the forward direction"};
  return std::nullopt;
}

Camera::Camera(const CameraSpec& spec)
    : m_spec(validated(spec)),
      m_frame(spec.beta, Event{spec.time_s, spec.position_m}),
      m_aberration(spec.beta),
      m_sampler(spec.samples_per_pixel, spec.seed) {
  m_forward = spec_forward(spec, m_aberration).normalized();
  m_up = (spec.up - spec.up.dot(m_forward) * m_forward).normalized();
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
