// The pinhole camera in S' and its stratified, deterministic pixel samples.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "view/camera.hpp"
#include "view/pixel_sampler.hpp"

namespace relrad {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

CameraSpec basic_spec() {
  CameraSpec s;
  s.position_m = Eigen::Vector3d(0.278, 0.273, -0.8);
  s.forward = Eigen::Vector3d::UnitZ();
  s.up = Eigen::Vector3d::UnitY();
  s.vertical_fov_deg = 40.0;
  s.width = 64;
  s.height = 48;
  s.samples_per_pixel = 4;
  return s;
}

TEST(Camera, PinholeGeometry) {
  const Camera cam(basic_spec());
  EXPECT_LT((cam.direction(32, 24) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  // Top and bottom film edges are vfov / 2 off the axis.
  EXPECT_NEAR(std::acos(cam.direction(32, 0).dot(cam.forward())) / deg, 20.0, 1e-12);
  EXPECT_GT(cam.direction(32, 0).y(), 0.0);  // row 0 is the top
  // Right-handed: looking along +z with +y up, the right of the image is -x.
  EXPECT_LT((cam.right() - Eigen::Vector3d(-1.0, 0.0, 0.0)).norm(), 1e-15);
  EXPECT_LT(cam.direction(64, 24).x(), 0.0);
  // Square pixels: the horizontal half-width is aspect * tan(vfov / 2).
  const Eigen::Vector3d edge = cam.direction(64, 24);
  EXPECT_NEAR(-edge.x() / edge.z(), 64.0 / 48.0 * std::tan(20.0 * deg), 1e-14);
  for (double x : {0.0, 10.5, 63.9}) {
    for (double y : {0.0, 7.25, 47.0}) {
      const auto p = cam.project(cam.direction(x, y));
      ASSERT_TRUE(p.has_value());
      EXPECT_NEAR(p->x(), x, 1e-10);
      EXPECT_NEAR(p->y(), y, 1e-10);
    }
  }
  EXPECT_FALSE(cam.project(-Eigen::Vector3d::UnitZ()).has_value());
}

TEST(Camera, LookAtAberratesTheSceneDirection) {
  CameraSpec s = basic_spec();
  s.beta = Eigen::Vector3d(0.6, 0.0, 0.3);
  s.look_at_m = Eigen::Vector3d(1.0, 0.5, 2.0);
  const Camera cam(s);
  const Eigen::Vector3d scene_dir = (*s.look_at_m - s.position_m).normalized();
  const CameraRay centre = cam.ray(32, 24);
  // The image centre traces back, in S, exactly to the target.
  EXPECT_LT((centre.direction_scene - scene_dir).norm(), 1e-12);
  // ... but the S' direction differs (aberration), toward the motion.
  EXPECT_GT(centre.direction_observer.dot(s.beta.normalized()), scene_dir.dot(s.beta.normalized()));
  // At rest, look-at is the plain direction.
  s.beta = Eigen::Vector3d::Zero();
  EXPECT_LT((Camera(s).forward() - scene_dir).norm(), 1e-15);
}

TEST(Camera, RayDopplerAlongAndAgainstMotion) {
  CameraSpec s = basic_spec();
  s.beta = Eigen::Vector3d(0.0, 0.0, 0.8);
  const Camera cam(s);
  EXPECT_NEAR(cam.ray(32, 24).doppler, std::sqrt(0.2 / 1.8), 1e-15);
  s.forward = -Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(Camera(s).ray(32, 24).doppler, std::sqrt(1.8 / 0.2), 1e-14);
}

TEST(Camera, RejectsBadSpecs) {
  CameraSpec s = basic_spec();
  s.vertical_fov_deg = 180.0;
  EXPECT_THROW(Camera{s}, std::invalid_argument);
  s.vertical_fov_deg = 0.0;
  EXPECT_THROW(Camera{s}, std::invalid_argument);
  s = basic_spec();
  s.up = Eigen::Vector3d(0.0, 0.0, 2.0);
  EXPECT_THROW(Camera{s}, std::invalid_argument);
  s = basic_spec();
  s.beta = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_THROW(Camera{s}, std::invalid_argument);
}

TEST(Camera, SamplesAreDeterministicAndInsideTheirPixel) {
  CameraSpec s = basic_spec();
  s.seed = 42;
  const Camera a(s), b(s);
  s.seed = 43;
  const Camera c(s);
  int differ = 0;
  for (int k = 0; k < 4; ++k) {
    const CameraRay ra = a.sample(5, 7, k), rb = b.sample(5, 7, k), rc = c.sample(5, 7, k);
    EXPECT_EQ(ra.film, rb.film);
    EXPECT_EQ(ra.direction_observer, rb.direction_observer);
    differ += ra.film != rc.film;
    EXPECT_GE(ra.film.x(), 5.0);
    EXPECT_LT(ra.film.x(), 6.0);
    EXPECT_GE(ra.film.y(), 7.0);
    EXPECT_LT(ra.film.y(), 8.0);
  }
  EXPECT_GT(differ, 0);
  EXPECT_THROW(a.sample(64, 0, 0), std::out_of_range);
}

TEST(PixelSampler, CorrelatedMultiJitterStratifies) {
  for (int n : {1, 2, 4, 7, 9, 16, 30}) {
    const PixelSampler sampler(n, 7);
    const int m = static_cast<int>(std::floor(std::sqrt(n) + 1e-9));
    const int rows = (n + m - 1) / m;
    for (std::uint64_t pixel : {0ull, 1ull, 12345ull}) {
      std::set<int> xs, ys, cells;
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d o = sampler.offset(pixel, k);
        ASSERT_GE(o.minCoeff(), 0.0);
        ASSERT_LT(o.maxCoeff(), 1.0);
        xs.insert(static_cast<int>(o.x() * m * rows));  // 1D strata in x: m * rows of them
        ys.insert(static_cast<int>(o.y() * n));         // 1D strata in y: n of them
        cells.insert(static_cast<int>(o.x() * m) * rows + static_cast<int>(o.y() * n) / m);
      }
      EXPECT_EQ(static_cast<int>(xs.size()), n) << n;
      EXPECT_EQ(static_cast<int>(ys.size()), n) << n;
      if (m * m == n) {
        EXPECT_EQ(static_cast<int>(cells.size()), n) << n;  // one per 2D cell
      }
    }
  }
}

}  // namespace
}  // namespace relrad
