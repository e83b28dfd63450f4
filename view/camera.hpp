// The observer's pinhole camera, at rest in the observer frame S'.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "view/aberration.hpp"
#include "view/observer_frame.hpp"
#include "view/pixel_sampler.hpp"

namespace relrad {

/// Samples per pixel of the commands (view, fly) when none is given: with correlated
/// multi-jittered sampling (pixel_sampler.hpp) a straight edge crosses at most 2 sqrt(n) - 1 of
/// a pixel's n strata, so its coverage is off by at most sqrt((2 sqrt(n) - 1) / 4) / n RMS:
/// 0.083 of a pixel at 16 (1 sample: up to 0.5, a ragged edge). CameraSpec's own default of 1
/// serves passes that need no antialiasing (the exposure pass, tests of single rays).
inline constexpr int default_samples_per_pixel = 16;

/// Everything that defines a picture. Directions need not be unit vectors.
struct CameraSpec {
  /// The event where the picture is taken, in the scene frame S: position in m, time in s.
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double time_s = 0.0;
  /// Observer velocity in S, units of c, |beta| < 1.
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();
  /// If set, a scene point (S, m) to put at the image centre. The forward direction is then the
  /// S' direction in which the observer sees that point: the S direction from position_m to the
  /// point, aberrated into S'. (The scene is static, so the point is seen along that straight
  /// line in S whenever the picture is taken.) Otherwise `forward` is used.
  std::optional<Eigen::Vector3d> look_at_m;
  /// Viewing direction of the image centre, in S' (ignored when look_at_m is set).
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  /// Up hint in S', made orthogonal to forward; must not be parallel to it.
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  /// Vertical field of view in degrees, in (0, 180).
  double vertical_fov_deg = 40.0;
  int width = 640;
  int height = 480;
  int samples_per_pixel = 1;
  /// Seed of the pixel jitter; the image is a pure function of it.
  std::uint64_t seed = 0;
};

/// Why a CameraSpec cannot make a camera: the field at fault ("vertical_fov_deg", "film",
/// "samples_per_pixel", "beta", "look_at_m", "forward", "up") and the reason in words.
struct CameraSpecProblem {
  std::string field;
  std::string reason;
};

/// The first problem of spec, or nullopt when Camera(spec) succeeds. Lets callers name the
/// option or file key at fault before any work, instead of catching the constructor's error.
std::optional<CameraSpecProblem> camera_spec_problem(const CameraSpec& spec);

/// One camera sample: the viewing direction in S' (what the pixel shows), the scene-frame
/// viewing direction to trace from position_m, and the Doppler factor D = lambda' / lambda of
/// the light arriving along it.
struct CameraRay {
  Eigen::Vector3d direction_observer;
  Eigen::Vector3d direction_scene;
  double doppler = 1.0;
  /// Film position in pixels: x right from the left edge, y down from the top edge.
  Eigen::Vector2d film;
};

/// Pinhole camera in S'. Film: width x height pixels, pixel (0, 0) at the top left; the image
/// plane spans tan(vfov / 2) vertically at unit distance, pixels are square. The right vector
/// is forward x up (right-handed scene axes).
class Camera {
 public:
  /// Validates the spec (throws std::invalid_argument with the reason).
  explicit Camera(const CameraSpec& spec);

  const CameraSpec& spec() const { return m_spec; }
  int width() const { return m_spec.width; }
  int height() const { return m_spec.height; }
  int samples_per_pixel() const { return m_spec.samples_per_pixel; }
  const ObserverFrame& frame() const { return m_frame; }
  const Aberration& aberration() const { return m_aberration; }
  /// Orthonormal S' basis: forward, right, up.
  const Eigen::Vector3d& forward() const { return m_forward; }
  const Eigen::Vector3d& right() const { return m_right; }
  const Eigen::Vector3d& up() const { return m_up; }

  /// S' viewing direction (unit) through film position (x, y) in pixels.
  Eigen::Vector3d direction(double film_x, double film_y) const;
  /// Film position in pixels of an S' viewing direction; empty if it points behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& direction_observer) const;
  /// Sample `sample` of pixel (px, py): a stratified, jittered film position and its ray.
  CameraRay sample(int px, int py, int sample) const;
  /// The ray through an arbitrary film position (pixels).
  CameraRay ray(double film_x, double film_y) const;

 private:
  CameraSpec m_spec;
  ObserverFrame m_frame;
  Aberration m_aberration;
  PixelSampler m_sampler;
  Eigen::Vector3d m_forward, m_right, m_up;
  double m_tan_half_fov;  // half-height of the image plane at unit distance
};

}  // namespace relrad
