// Per-patch observer fields (view/observer_fields.hpp) on a small solved Cornell-like box.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "tests/radiosity/solver_scenes.hpp"
#include "view/aberration.hpp"
#include "view/observer_fields.hpp"

namespace relrad {
namespace {

/// The box of solver_scenes.hpp (open at z = 0) on a grid wide enough for |beta| <= 0.6:
/// D in [0.5, 2] needs scene wavelengths 180-1660 nm.
const Solution& box_solution() {
  static const Solution solution = [] {
    Scene scene = test::cornell_scene(0.25, 8);
    scene.grid = WavelengthGrid(150.0, 2500.0, 24);
    SolverOptions options;
    options.threads = 1;
    return solve_radiosity(std::move(scene), options);
  }();
  return solution;
}

struct Fixture {
  SceneView view{box_solution()};
  ObserverState observer{Eigen::Vector3d(0.3, 0.45, -0.7), 2e-9, Eigen::Vector3d(0.2, 0.1, 0.5)};
};

TEST(ObserverFields, DopplerAndDirectionAreTheAberrationOfTheCentroidDirection) {
  Fixture f;
  const Shader shader(f.view, f.observer.beta.norm(), {});
  const ObserverFields fields = compute_observer_fields(f.view, shader, f.observer);
  const Aberration ab(f.observer.beta);
  const PatchMesh& mesh = f.view.mesh();
  ASSERT_EQ(fields.doppler.size(), static_cast<size_t>(mesh.face_count()));
  for (int i = 0; i < mesh.face_count(); ++i) {
    const Eigen::Vector3d d = (mesh.centroid(i) - f.observer.position_m).normalized();
    const Eigen::Vector3d d_obs = ab.view_to_observer(d);
    // 1e-12: the apparent-position route (boost of the emission event) and the photon-momentum
    // route (Aberration) differ only by rounding of order-1 quantities.
    EXPECT_LT((fields.direction_observer[i] - d_obs).norm(), 1e-12) << i;
    EXPECT_NEAR(fields.doppler[i], ab.doppler_for_view(d_obs), 1e-12) << i;
    // Eq. 6 directly: D = 1 / (gamma (1 - beta . k)), k = -d.
    EXPECT_NEAR(fields.doppler[i], 1.0 / (ab.gamma() * (1.0 + f.observer.beta.dot(d))), 1e-12);
    // r' = r / D (Eq. 25): the emission event's distance in S'.
    EXPECT_NEAR(fields.apparent_distance_m[i], fields.distance_m[i] / fields.doppler[i],
                1e-12 * fields.distance_m[i]);
  }
}

TEST(ObserverFields, SearchlightModeGainIsDToTheMinusFour) {
  Fixture f;
  ShadingOptions options;
  options.mode = ViewMode::Searchlight;
  const Shader shader(f.view, f.observer.beta.norm(), options);
  const ObserverFields fields = compute_observer_fields(f.view, shader, f.observer);
  const PatchMesh& mesh = f.view.mesh();
  int front = 0;
  for (int i = 0; i < mesh.face_count(); ++i) {
    const Eigen::Vector3d d = mesh.centroid(i) - f.observer.position_m;
    if (mesh.normal(i).dot(d) >= 0.0) {
      EXPECT_EQ(fields.xyz[i].y(), 0.0) << "seen from behind: black";
      continue;
    }
    if (!(fields.rest_luminance[i] > 0.0)) continue;
    ++front;
    // Searchlight mode scales the rest-frame radiance by D^-4 without shifting (view_mode.hpp);
    // 1e-5 relative: the colour tables' interpolation tolerance (1e-5 of the colour).
    EXPECT_NEAR(fields.gain[i], std::pow(fields.doppler[i], -4.0),
                1e-5 * std::pow(fields.doppler[i], -4.0))
        << i;
  }
  EXPECT_GT(front, 10);
}

TEST(ObserverFields, AtRestObservedEqualsRestFrameLuminance) {
  Fixture f;
  f.observer.beta.setZero();
  const Shader shader(f.view, 0.0, {});
  const ObserverFields fields = compute_observer_fields(f.view, shader, f.observer);
  for (size_t i = 0; i < fields.doppler.size(); ++i) {
    EXPECT_EQ(fields.doppler[i], 1.0);
    if (fields.xyz[i].y() > 0.0) {
      EXPECT_EQ(fields.xyz[i].y(), fields.rest_luminance[i]);
    }
    EXPECT_NEAR(fields.apparent_distance_m[i], fields.distance_m[i], 1e-15);
  }
}

TEST(ObserverFields, VisibleMeansFrontFacingAndFirstHit) {
  Fixture f;
  const Shader shader(f.view, f.observer.beta.norm(), {});
  const ObserverFields fields = compute_observer_fields(f.view, shader, f.observer);
  const PatchMesh& mesh = f.view.mesh();
  int visible = 0, hidden_front = 0;
  for (int i = 0; i < mesh.face_count(); ++i) {
    const Eigen::Vector3d d = (mesh.centroid(i) - f.observer.position_m).normalized();
    Ray ray;
    ray.origin = f.observer.position_m.cast<float>();
    ray.direction = d.cast<float>();
    const Hit hit = f.view.engine().closest_hit(ray);
    const bool front = mesh.normal(i).dot(d) < 0.0;
    // The first hit is the patch itself, or a point within float rounding of its centroid
    // (1e-4 relative, the margin compute_observer_fields leaves).
    const bool first = hit.face == i || hit.t > fields.distance_m[i] * (1.0 - 1e-4);
    EXPECT_EQ(fields.visible[i] == 1, front && first) << i;
    visible += fields.visible[i];
    hidden_front += front && !first;
  }
  // From outside the open side, the box's inside is visible and the block hides some of it.
  EXPECT_GT(visible, 20);
  EXPECT_GT(hidden_front, 0);
}

}  // namespace
}  // namespace relrad
