// The viewer's GLSL colour math (view/web/colour.js, run by colour_check.html in headless
// Chromium) against the C++ of relrad view (ObservedRadiance) on a table of (spectrum, D) in
// every mode: the reflected radiance of vertices of the Cornell box, and its lamps' emission
// (the measured lamp: tabulated, zero outside 400-700 nm; the blackbody lamp).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <sstream>

#include "browser.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "io/formats/web/web_scene.hpp"
#include "view/observed_radiance.hpp"
#include "view/scene_view.hpp"

namespace relrad::web_test {
namespace {

/// D from the smallest to the largest the solution serves at its max_beta 0.9 (k = 0.2294).
const std::vector<double> dopplers = {0.2295, 0.3, 0.5, 0.8, 1.0, 1.3, 2.0, 3.0, 4.35};

void check_scene(const std::string& scene) {
  const std::filesystem::path vtp = solved_example(scene);
  const Solution solution = read_solution(vtp);
  const SceneView view(solution);
  std::vector<int> vertices;
  for (int k = 0; k < 40; ++k) vertices.push_back(k * (view.mesh().vertex_count() - 1) / 39);
  std::ostringstream url;
  url << "file://" << std::filesystem::absolute(exported_viewer(vtp) / "colour_check.html").string()
      << "?vertices=";
  for (size_t i = 0; i < vertices.size(); ++i) url << (i ? "," : "") << vertices[i];
  url << "&d=";
  for (size_t i = 0; i < dopplers.size(); ++i) url << (i ? "," : "") << dopplers[i];
  const nlohmann::json out = open_page(url.str(), 64, 64);
  ASSERT_FALSE(out.is_null());
  const auto emitters = out["materials"].get<std::vector<int>>();
  ASSERT_FALSE(emitters.empty());
  double worst_reflected = 0.0, worst_emitted = 0.0;
  for (const char* name : {"full", "geometry", "doppler", "searchlight", "chang1996"}) {
    const ObservedRadiance observed(solution.scene.grid, *parse_view_mode(name));
    const auto& cases = out["modes"][name];
    ASSERT_EQ(cases.size(), vertices.size() + emitters.size());
    for (size_t c = 0; c < cases.size(); ++c)
      for (size_t k = 0; k < dopplers.size(); ++k) {
        Eigen::Vector3d exact;
        if (c < vertices.size()) {
          const float* r = view.vertex_radiance(vertices[c]);
          const std::vector<double> radiance(r, r + view.bins());
          exact = observed.reflected_xyz(radiance, dopplers[k]);
        } else {
          exact = observed.emission_xyz(*solution.scene.materials[emitters[c - vertices.size()]].emission, dopplers[k]);
        }
        const auto js = cases[c][k].get<std::vector<double>>();
        const double scale = exact.cwiseAbs().maxCoeff();
        double error = 0.0;
        for (int i = 0; i < 3; ++i) error = std::max(error, std::fabs(js[i] - exact[i]));
        error = scale > 0.0 ? error / scale : error;
        (c < vertices.size() ? worst_reflected : worst_emitted) =
            std::max(c < vertices.size() ? worst_reflected : worst_emitted, error);
        // Tolerance: float32 arithmetic of the shader (each bin weight is a difference of two
        // running CMF integrals up to 106 nm, so it carries ~2 x 106 x 2^-24 = 1.3e-5 nm against
        // visible bins' weights of 1-40 nm; D^-5 and ln D add a few ulps) for reflected light,
        // plus the emission table's own interpolation error (<= 1e-5, io/formats/web) for lamps.
        const double tolerance = c < vertices.size() ? 2e-5 : 3e-5;
        EXPECT_LE(error, tolerance) << scene << " mode " << name << " case " << c << " D " << dopplers[k]
                                    << ": js " << js[0] << "," << js[1] << "," << js[2] << " C++ "
                                    << exact.transpose();
      }
  }
  std::cout << "relrad web colour check " << scene << ": largest relative XYZ difference GLSL - C++ "
            << worst_reflected << " (reflected, " << vertices.size() << " vertices), " << worst_emitted
            << " (emitters), " << dopplers.size() << " D values, 5 modes\n";
}

TEST(WebColourMath, MeasuredCornellBoxMatchesCpp) { check_scene("cornell_box/cornell_box.json"); }
TEST(WebColourMath, BlackbodyCornellBoxMatchesCpp) { check_scene("cornell_box/cornell_box_blackbody.json"); }

}  // namespace
}  // namespace relrad::web_test
