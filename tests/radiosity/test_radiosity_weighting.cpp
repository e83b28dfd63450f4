// Radiosity-weighted cluster links (SolverOptions::radiosity_weighted): a link from a cluster
// carries what its parts send, not the cluster's mean radiosity times its mean form factor.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "closed_forms.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using V = Eigen::Vector3d;

// A 5 cm receiver 0.5 m above a floor of two emitters: a bright 0.5 m square under it and a
// dim 2 x 0.5 m strip beside it. Links coarse enough (epsilon 50) to take parts of the floor as
// clusters: unweighted, a cluster sends its mean radiosity with its mean form factor, and the
// receiver over the bright part gets 0.93-0.95 of the closed form (4 seeds). Weighted, each
// link carries the radiosities its rays' source ends have: 0.997-1.013 with 256 rays per link
// (seeds 1-4, mean 1.005), so the mean over the seeds is held to 1.5% of the closed form (about
// 3 standard errors of that mean) and the unweighted mean to below 0.96.
TEST(RadiosityWeighting, AClusterBrightUnderTheReceiverSendsWhatItsPartsSend) {
  const double h = 0.5, bright = 10.0, dim = 1.0;  // exitances, W m^-2 nm^-1
  std::vector<Surface> s;
  s.push_back(test::surface(make_rectangle(V(0, 0, 0), V(0.5, 0, 0), V(0, 0.5, 0)), 1, 0.1,
                            "bright"));
  s.push_back(test::surface(make_rectangle(V(0.5, 0, 0), V(2.0, 0, 0), V(0, 0.5, 0)), 2, 0.1,
                            "dim"));
  s.push_back(test::surface(make_rectangle(V(0.225, 0.225, h), V(0, 0.05, 0), V(0.05, 0, 0)), 0,
                            0.05, "receiver"));
  const Scene scene = test::make_scene(
      std::move(s), {test::material(0.5), test::material(0.0, bright), test::material(0.0, dim)},
      1);
  // The receiver's mean irradiance (W m^-2 nm^-1): the closed form at 4 x 4 Gauss points.
  const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  double exact = 0.0;
  for (double u0 : {0.0, 0.5})
    for (double u1 : g)
      for (double v0 : {0.0, 0.5})
        for (double v1 : g) {
          const double px = 0.225 + 0.05 * (u0 + 0.5 * u1), py = 0.225 + 0.05 * (v0 + 0.5 * v1);
          exact += (bright * test::rectangle_form_factor(px, py, h, 0, 0.5, 0, 0.5) +
                    dim * test::rectangle_form_factor(px, py, h, 0.5, 2.5, 0, 0.5)) / 16;
        }
  double mean_ratio[2] = {0.0, 0.0};
  for (bool weighted : {false, true})
    for (unsigned long long seed = 1; seed <= 4; ++seed) {
      SolverOptions opt;
      opt.seed = seed;
      opt.refine_epsilon = 50.0;
      opt.first_pass_factor = 1.0;
      opt.shadow_rays = 256;
      opt.radiosity_weighted = weighted;
      const Solution sol = solve_radiosity(scene, opt);
      double irradiance = 0.0, area = 0.0;
      for (int f = 0; f < sol.scene.mesh.face_count(); ++f)
        if (sol.scene.mesh.surface(f) == 2) {
          irradiance += sol.scene.mesh.area(f) * test::band_total(sol.scene, sol.reflected, f);
          area += sol.scene.mesh.area(f);
        }
      irradiance /= area * 0.5 * sol.scene.grid.width_nm(0);  // reflectance 0.5, one bin
      mean_ratio[weighted] += irradiance / exact / 4;
    }
  EXPECT_LT(mean_ratio[0], 0.96) << "the unweighted cluster links should miss the bright part";
  EXPECT_NEAR(mean_ratio[1], 1.0, 0.015);
}

}  // namespace
}  // namespace relrad
