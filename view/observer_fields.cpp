#include "view/observer_fields.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "radiosity/cie.hpp"
#include "view/aberration.hpp"
#include "view/tonemap.hpp"

namespace relrad {

namespace {

/// The barycentric (u, v) of a face's centroid, as in Hit.
constexpr float centroid_uv = 1.0f / 3.0f;

void resize_all(ObserverFields& f, size_t n) {
  f.doppler.resize(n);
  f.xyz.resize(n);
  f.linear_srgb.resize(n);
  f.rest_luminance.resize(n);
  f.gain.resize(n);
  f.visible.resize(n);
  f.distance_m.resize(n);
  f.apparent_distance_m.resize(n);
  f.direction_observer.resize(n);
}

/// Whether the segment observer -> centroid of `face` is free and meets its front side.
bool sees_front(const SceneView& view, int face, const Eigen::Vector3d& origin,
                const Eigen::Vector3d& direction, double distance) {
  if (!(view.mesh().normal(face).dot(direction) < 0.0)) return false;
  Ray ray;
  ray.origin = origin.cast<float>();
  ray.direction = direction.cast<float>();
  // Stop 1e-4 short of the centroid (relative): float rounding of the segment's end must not
  // let the patch itself, or a coplanar neighbour at the centroid, count as a blocker.
  ray.t_far = static_cast<float>(distance * (1.0 - 1e-4));
  ray.ignore0 = face;
  return !view.engine().occluded(ray);
}

}  // namespace

Eigen::Vector3d apparent_position(const ObserverFrame& frame, const Eigen::Vector3d& p_m) {
  const Eigen::Vector3d offset = p_m - frame.origin().x_m;
  Eigen::Vector4d difference;  // (c dt, dx) of the emission event, m
  difference << -offset.norm(), offset;
  return frame.boost()(difference).tail<3>();
}

ObserverFields compute_observer_fields(const SceneView& view, const Shader& shader,
                                       const ObserverState& observer) {
  const PatchMesh& mesh = view.mesh();
  const size_t n = static_cast<size_t>(mesh.face_count());
  ObserverFields f;
  resize_all(f, n);
  const Aberration aberration(observer.beta);
  const ObserverFrame frame(observer.beta, Event{observer.time_s, observer.position_m});
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const int face = static_cast<int>(i);
      const Eigen::Vector3d offset = mesh.centroid(face) - observer.position_m;
      const double distance = offset.norm();
      const Eigen::Vector3d d_scene = offset / distance;
      const double doppler = aberration.doppler_from_scene(-d_scene);
      const Hit hit{face, static_cast<float>(distance), centroid_uv, centroid_uv};
      const Eigen::Vector3d xyz = shader.shade(hit, d_scene, doppler).xyz;
      // The front side at rest: looking straight at it (against its normal), D = 1.
      const double rest = shader.shade(hit, -mesh.normal(face), 1.0).xyz[1];
      f.doppler[i] = doppler;
      f.xyz[i] = xyz;
      f.linear_srgb[i] = bring_into_gamut(xyz_to_linear_srgb(xyz));
      f.rest_luminance[i] = rest;
      f.gain[i] = rest > 0.0 ? xyz[1] / rest : std::numeric_limits<double>::quiet_NaN();
      f.visible[i] = sees_front(view, face, observer.position_m, d_scene, distance) ? 1 : 0;
      f.distance_m[i] = distance;
      const Eigen::Vector3d apparent = apparent_position(frame, mesh.centroid(face));
      f.apparent_distance_m[i] = apparent.norm();
      f.direction_observer[i] = apparent.normalized();
    }
  });
  return f;
}

}  // namespace relrad
