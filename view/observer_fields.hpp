// Per-patch quantities that depend on the observer: what each patch centre looks like from one
// event with one velocity (Doppler factor, observed colour, searchlight gain, visibility).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "view/observer_frame.hpp"
#include "view/renderer.hpp"
#include "view/scene_view.hpp"

namespace relrad {

/// The observer: an event in S and a velocity (units of c, |beta| < 1).
struct ObserverState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double time_s = 0.0;
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();
};

/// Per patch (index = face of the PatchMesh), all for the light leaving the patch centroid
/// toward the observer. The observed values are those of the patch as if nothing blocked it
/// (see `visible`); a patch seen from behind is black (surfaces are one-sided).
struct ObserverFields {
  /// D = lambda' / lambda of that light (Weiskopf et al. 1999, Eq. 6).
  std::vector<double> doppler;
  /// Observed CIE XYZ, Y = luminance, cd m^-2, in the shading mode.
  std::vector<Eigen::Vector3d> xyz;
  /// Observed linear sRGB (D65), absolute (luminance in cd m^-2), brought into gamut.
  std::vector<Eigen::Vector3d> linear_srgb;
  /// Luminance of the front side in S (D = 1), cd m^-2.
  std::vector<double> rest_luminance;
  /// Observed luminance / rest luminance (the searchlight and colour-shift gain together);
  /// NaN where the rest luminance is 0 (a black patch has no gain).
  std::vector<double> gain;
  /// 1 if the observer sees the front of the patch centre with nothing in between, else 0.
  std::vector<unsigned char> visible;
  /// Scene-frame distance observer - centroid, m, and that of the emission event in S'
  /// (r' = r / D, the apparent distance).
  std::vector<double> distance_m, apparent_distance_m;
  /// S' viewing direction toward the centroid (unit, axes of the pure boost).
  std::vector<Eigen::Vector3d> direction_observer;
};

/// Evaluate every patch for one observer. shader must have been built for a speed >= |beta|
/// (Shader(view, |beta|, options)): its tables then serve every D met here and D = 1. Patches
/// in parallel (TBB); the result does not depend on the thread count.
ObserverFields compute_observer_fields(const SceneView& view, const Shader& shader,
                                       const ObserverState& observer);

/// Where the observer sees the scene point p (at rest in S, m): the emission event on its past
/// light cone, (t0 - |p - x0| / c, p), in the observer's rest frame S' relative to the
/// observation event (t0, x0) = frame.origin(): origin on the observer, axes of the pure boost.
/// Its direction is the aberrated viewing direction and its length r / D (r = |p - x0|).
/// Formed from the difference (-r, p - x0), so a large t0 costs no precision.
Eigen::Vector3d apparent_position(const ObserverFrame& frame, const Eigen::Vector3d& p_m);

}  // namespace relrad
