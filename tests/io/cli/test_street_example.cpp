// The street example (examples/street/street.json, after Chang et al.'s STREET in Weiskopf,
// Kraus, Ruder 1999, Figs. 4-7): an observer rushing into the street at 0.8c sees straight ahead
// full / rest = D^-4 = 81 and full / chang1996 = D^-3 = 27 in total radiance (Eq. 15 against
// Chang et al.'s Eq. 38), on the scene file itself, solved in-process at a modest resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "io/formats/scene/scene_reader.hpp"
#include "radiosity/solver.hpp"
#include "view/aberration.hpp"
#include "view/renderer.hpp"

namespace relrad {
namespace {

const std::filesystem::path street_dir = std::filesystem::path(RELRAD_SOURCE_DIR) / "examples/street";

/// The observer of examples/street/run.sh: eye height 1.7 m on the street's axis, 2 m before
/// the first houses, rushing along +z (the street) at 0.8c.
const Eigen::Vector3d eye(0.0, 1.7, -2.0);
constexpr double speed = 0.8;

/// Result of one probe: what was hit and what the observer measures.
struct Probe {
  std::string material;
  Eigen::Vector3d point;
  double doppler = 0.0;
  Sample sample;
};

/// The street scene at 1500 patches instead of the file's 6000 (the ratios below do not depend
/// on the mesh: every mode scales the same scene-frame radiance), solved once for the suite.
class StreetExample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::ifstream in(street_dir / "street.json");
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json scene = nlohmann::json::parse(text.str(), nullptr, true, true);
    scene["meshing"]["patch_count"] = 1500;
    Diagnostics diagnostics;
    Scene loaded = load_scene_text(scene.dump(), "street.json", street_dir, diagnostics);
    SolverOptions options;
    solution = std::make_unique<Solution>(solve_radiosity(std::move(loaded), options));
    view = std::make_unique<SceneView>(*solution);
  }
  static void TearDownTestSuite() {
    view.reset();
    solution.reset();
  }

  /// Probe as `relrad probe` does: the observer-frame direction d_observer (unit), for an
  /// observer at `eye` with velocity beta (units of c), in `mode`.
  static Probe probe(const Eigen::Vector3d& beta, const Eigen::Vector3d& d_observer, ViewMode mode,
                     std::vector<double> spectral_nm = {}) {
    const Aberration aberration(beta);
    const Eigen::Vector3d d_scene = aberration.view_to_scene(d_observer);
    Probe p;
    p.doppler = aberration.doppler_for_view(d_observer);
    Ray ray;
    ray.origin = eye.cast<float>();
    ray.direction = d_scene.cast<float>();
    const Hit hit = view->engine().closest_hit(ray);
    EXPECT_GE(hit.face, 0) << "the probe ray escapes";
    if (hit.face < 0) return p;
    const Scene& scene = solution->scene;
    p.material = scene.materials[scene.mesh.material(hit.face)].name;
    p.point = eye + static_cast<double>(hit.t) * d_scene;
    ShadingOptions options;
    options.mode = mode;
    options.spectral_nm = std::move(spectral_nm);
    const Shader shader(*view, beta.norm(), options);
    p.sample = shader.shade(hit, d_scene, p.doppler);
    return p;
  }

  static std::unique_ptr<Solution> solution;
  static std::unique_ptr<SceneView> view;
};

std::unique_ptr<Solution> StreetExample::solution;
std::unique_ptr<SceneView> StreetExample::view;

// Tolerance of the ratios: every mode multiplies the same scene-frame total (the same hit, the
// same interpolated solution) by D^-q, so the solver's error (residual 1e-4 of the power) and
// the binning error cancel exactly; what remains is D in double (gamma (1 + beta cos theta'),
// a few ulp) raised to the 4th power: 1e-12 relative is ~4000 ulp of headroom.
constexpr double ratio_tolerance = 1e-12;

TEST_F(StreetExample, StraightAheadAtTheEndHouseFullIs81TimesRestAnd27TimesChang) {
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  const Probe full = probe(speed * forward, forward, ViewMode::Full);
  const Probe chang = probe(speed * forward, forward, ViewMode::Chang1996);
  const Probe rest = probe(Eigen::Vector3d::Zero(), forward, ViewMode::Full);
  // Straight ahead is not aberrated: the same point of the end house's front, lit by the lamps.
  EXPECT_EQ(full.material, "plaster");
  EXPECT_NEAR(full.point.z(), 64.0, 1e-4);
  EXPECT_NEAR((rest.point - full.point).norm(), 0.0, 1e-9);
  // D = sqrt((1 - beta) / (1 + beta)) = 1/3 at 0.8c.
  EXPECT_NEAR(full.doppler, 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(rest.doppler, 1.0, 1e-15);
  ASSERT_GT(rest.sample.total, 0.0) << "the end house is dark: the lamps do not reach it";
  EXPECT_NEAR(full.sample.total / rest.sample.total, 81.0, 81.0 * ratio_tolerance);
  EXPECT_NEAR(full.sample.total / chang.sample.total, 27.0, 27.0 * ratio_tolerance);
}

TEST_F(StreetExample, StraightAtALampFullIs81TimesRestAnd27TimesChang) {
  // Fly straight at the head of lamp l2 (centre (-4.8, 4.675, 28) m): emission dominates.
  const Eigen::Vector3d forward = (Eigen::Vector3d(-4.8, 4.675, 28.0) - eye).normalized();
  const Probe full = probe(speed * forward, forward, ViewMode::Full);
  const Probe chang = probe(speed * forward, forward, ViewMode::Chang1996);
  const Probe rest = probe(Eigen::Vector3d::Zero(), forward, ViewMode::Full);
  EXPECT_EQ(full.material, "lamp");
  EXPECT_NEAR(full.doppler, 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(full.sample.total / rest.sample.total, 81.0, 81.0 * ratio_tolerance);
  EXPECT_NEAR(full.sample.total / chang.sample.total, 27.0, 27.0 * ratio_tolerance);
}

/// Sum of the observed spectrum over the observer-frame images [D e_i, D e_i+1) of the grid's
/// bins, on which a reflected spectrum is piecewise constant: the spectral path's total.
double integrate_observed(const Probe& p, const WavelengthGrid& grid) {
  double sum = 0.0;
  for (int i = 0; i < grid.bins(); ++i)
    sum += p.sample.spectral[i] * p.doppler * grid.width_nm(i);
  return sum;
}

TEST_F(StreetExample, SpectralLawIntegratesToTheTotalLawForFullButNotForChang) {
  // The end house reflects only (no emission), so its observed spectrum is piecewise constant
  // on the shifted bins and integrates exactly; sampled at the shifted bin centres.
  const WavelengthGrid& grid = solution->scene.grid;
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  const double d = 1.0 / 3.0;
  std::vector<double> centres;
  for (int i = 0; i < grid.bins(); ++i) centres.push_back(d * 0.5 * (grid.lower_nm(i) + grid.upper_nm(i)));
  const Probe full = probe(speed * forward, forward, ViewMode::Full, centres);
  const Probe chang = probe(speed * forward, forward, ViewMode::Chang1996, centres);
  const Probe rest = probe(Eigen::Vector3d::Zero(), forward, ViewMode::Full);
  // The spectral radiances come from per-bin float vertex data, the totals from a float
  // per-vertex sum of the same 64 bins (SceneView): the float sum's rounding is at most
  // 63 x 2^-24 = 3.8e-6 relative, plus a few float roundings of the interpolation.
  constexpr double float_sum_tolerance = 5e-6;
  // Eq. 14 integrates to Eq. 15: int D^-5 L(l'/D) dl' = D^-4 L.
  EXPECT_NEAR(integrate_observed(full, grid) / full.sample.total, 1.0, float_sum_tolerance);
  // Chang et al.'s spectral law (their Eq. 39) integrates to the rest total L, not to their
  // total law D^-1 L (Eq. 38): the two disagree by the factor D.
  EXPECT_NEAR(integrate_observed(chang, grid) / rest.sample.total, 1.0, float_sum_tolerance);
  EXPECT_NEAR(integrate_observed(chang, grid) / chang.sample.total, d, d * float_sum_tolerance);
}

}  // namespace
}  // namespace relrad
