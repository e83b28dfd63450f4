// The sun example (examples/sun/sun.json, after Weiskopf, Kraus, Ruder 1999, Figs. 8 and 9):
// the scene file's sun is the only emitter and an absolute 5762 K blackbody, so the observer of
// examples/sun/run.sh, passing it at 0.5c, sees at the disc centre Planck(l', 5762 K / D) with
// D = 1 / gamma. The general law (any direction, an enclosing blackbody) is checked in
// tests/view/test_renderer.cpp; this pins the example scene and its observer.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "io/formats/scene/scene_reader.hpp"
#include "radiosity/spectrum.hpp"
#include "radiosity/solver.hpp"
#include "view/aberration.hpp"
#include "view/renderer.hpp"

namespace relrad {
namespace {

TEST(SunExample, DiscCentreAtHalfLightSpeedIsPlanckAtTemperatureOverD) {
  const std::filesystem::path dir = std::filesystem::path(RELRAD_SOURCE_DIR) / "examples/sun";
  std::ifstream in(dir / "sun.json");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json json = nlohmann::json::parse(text.str(), nullptr, true, true);
  // The emission is exact at any patching; a coarse mesh keeps the solve short.
  json["meshing"]["patch_count"] = 300;
  Diagnostics diagnostics;
  Scene scene = load_scene_text(json.dump(), "sun.json", dir, diagnostics);
  int emitters = 0;
  for (const Material& m : scene.materials) emitters += m.emission.has_value();
  EXPECT_EQ(emitters, 1) << "the sun must be the only light source";
  const Solution solution = solve_radiosity(std::move(scene), SolverOptions{});
  const SceneView view(solution);

  // run.sh's observer: at (0, 1, 0) m, beta = 0.5 along +x, the sun's centre at (0, 3, -8) m,
  // perpendicular to the motion in the scene frame.
  constexpr double temperature = 5762.0, speed = 0.5;
  const Eigen::Vector3d eye(0.0, 1.0, 0.0), centre(0.0, 3.0, -8.0);
  const Aberration aberration(Eigen::Vector3d(speed, 0.0, 0.0));
  const Eigen::Vector3d d_scene = (centre - eye).normalized();
  const Eigen::Vector3d d_observer = aberration.view_to_observer(d_scene);
  const double d = aberration.doppler_for_view(d_observer);
  EXPECT_NEAR(d, std::sqrt(1.0 - speed * speed), 1e-15);
  EXPECT_NEAR((aberration.view_to_scene(d_observer) - d_scene).norm(), 0.0, 1e-14);

  Ray ray;
  ray.origin = eye.cast<float>();
  ray.direction = d_scene.cast<float>();
  const Hit hit = view.engine().closest_hit(ray);
  ASSERT_GE(hit.face, 0);
  EXPECT_EQ(solution.scene.materials[solution.scene.mesh.material(hit.face)].name, "sun");

  ShadingOptions options;
  for (double nm = 360.0; nm <= 830.0; nm += 10.0) options.spectral_nm.push_back(nm);
  const Shader shader(view, speed, options);
  const Sample s = shader.shade(hit, d_scene, d);
  // Emission is evaluated in double at the exact shifted wavelength, and D^-5 Planck(l'/D, T)
  // = Planck(l', T/D) is an identity: only rounding remains (exponent hc/(l k T) < 8 here, so
  // ~1e-14). 1e-9 is far inside the 0.1% and still catches a wrong temperature or
  // scale (either changes the values by > 1e-4). The sun reflects nothing (reflectance 0).
  for (size_t k = 0; k < options.spectral_nm.size(); ++k) {
    const double want = planck_radiance(options.spectral_nm[k], temperature / d);
    EXPECT_NEAR(s.spectral[k] / want, 1.0, 1e-9) << options.spectral_nm[k] << " nm";
  }
  // Eq. 15 for a blackbody: sigma (T / D)^4 / pi, to double rounding.
  constexpr double stefan_boltzmann = 5.670374419e-8;  // W m^-2 K^-4 (CODATA 2018, exact)
  const double t_seen = temperature / d;
  EXPECT_NEAR(s.total / (stefan_boltzmann * std::pow(t_seen, 4) / std::numbers::pi), 1.0, 1e-12);
}

}  // namespace
}  // namespace relrad
