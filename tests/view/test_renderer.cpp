// The renderer against the physics: rest-frame render, Planck spectra of a moving observer,
// apparent size of a sphere, the Chang et al. factor, determinism and the range check.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "../radiosity/solver_scenes.hpp"
#include "mesh/primitives.hpp"
#include "radiosity/cie.hpp"
#include "view/emission_xyz_table.hpp"
#include "view/observed_radiance.hpp"
#include "view/renderer.hpp"

namespace relrad {
namespace {

constexpr double float_eps = 0x1.0p-24;  // unit roundoff of float (image storage)

/// A solution filled by hand: the scene's mesh and materials, the given grid, and a smooth,
/// strictly positive reflected radiosity at the vertices (varying with position and bin), so
/// that colours differ across the image. No solver involved.
Solution hand_solution(Scene scene, WavelengthGrid grid, bool reflect = true) {
  Solution s;
  s.scene = std::move(scene);
  s.scene.grid = std::move(grid);
  const PatchMesh& mesh = s.scene.mesh;
  const int bins = s.scene.grid.bins();
  s.reflected = Eigen::MatrixXf::Zero(mesh.face_count(), bins);
  s.emitted = Eigen::MatrixXf::Zero(mesh.face_count(), bins);
  s.vertex_reflected = Eigen::MatrixXf::Zero(mesh.vertex_count(), bins);
  if (!reflect) return s;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Eigen::Vector3d p = mesh.point(v);
    for (int i = 0; i < bins; ++i) {
      const double x = static_cast<double>(i) / bins;
      s.vertex_reflected(v, i) = static_cast<float>(
          1.0 + 0.5 * std::sin(3.0 * p.x() + 5.0 * x) + 0.4 * std::cos(2.0 * p.y() - 7.0 * x) +
          0.3 * p.z());
    }
  }
  return s;
}

/// The Cornell-like box of the solver tests (unit box open at z = 0, with a light and a block)
/// on a grid for observers up to 0.9c.
Solution cornell_solution() {
  return hand_solution(test::cornell_scene(0.1, 8), WavelengthGrid::for_max_beta(0.9, 64));
}

CameraSpec cornell_camera(const Eigen::Vector3d& beta, int width = 48, int height = 36) {
  CameraSpec spec;
  spec.position_m = Eigen::Vector3d(0.5, 0.5, -0.8);
  spec.look_at_m = Eigen::Vector3d(0.5, 0.45, 0.5);
  spec.beta = beta;
  spec.vertical_fov_deg = 60.0;
  spec.width = width;
  spec.height = height;
  spec.seed = 3;
  return spec;
}

/// The hits render() finds at 1 spp: the same 4 x 4 pixel packets (renderer.hpp) cast through
/// the batched engine, so that a reference computation sees bitwise the same hits.
std::vector<Hit> packet_hits(const SceneView& view, const Camera& camera) {
  std::vector<Hit> hits(static_cast<size_t>(camera.width()) * camera.height());
  for (int by = 0; by < camera.height(); by += 4)
    for (int bx = 0; bx < camera.width(); bx += 4) {
      std::vector<Ray> rays;
      std::vector<size_t> index;
      for (int y = by; y < std::min(by + 4, camera.height()); ++y)
        for (int x = bx; x < std::min(bx + 4, camera.width()); ++x) {
          Ray ray;
          ray.origin = camera.spec().position_m.cast<float>();
          ray.direction = camera.sample(x, y, 0).direction_scene.cast<float>();
          rays.push_back(ray);
          index.push_back(static_cast<size_t>(y) * camera.width() + x);
        }
      std::vector<Hit> h(rays.size());
      view.engine().closest_hit(rays, h);
      for (size_t k = 0; k < h.size(); ++k) hits[index[k]] = h[k];
    }
  return hits;
}

TEST(Renderer, RestFrameRenderIsPlainAndModeIndependent) {
  const Solution solution = cornell_solution();
  const SceneView view(solution);
  const Camera camera(cornell_camera(Eigen::Vector3d::Zero()));
  ShadingOptions options;
  const RenderedImage full = render(view, camera, options);
  const std::vector<Hit> hits = packet_hits(view, camera);
  const ObservedRadiance rest(view.grid(), ViewMode::Geometry);
  const int bins = view.bins();
  // Float pipeline: radiance interpolated and weighted in float, 64-term dot products of
  // non-negative terms, stored as float: (bins + 8) roundoffs of the value. Emitters: the
  // emission table's guaranteed 1e-5 (EmissionXyzTable tolerance) on top.
  const double tolerance = (bins + 8) * float_eps;
  int lit = 0;
  for (int y = 0; y < camera.height(); ++y)
    for (int x = 0; x < camera.width(); ++x) {
      const size_t p = static_cast<size_t>(y) * camera.width() + x;
      const CameraRay cr = camera.sample(x, y, 0);
      ASSERT_EQ(cr.doppler, 1.0);
      const Hit& hit = hits[p];
      Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
      double total = 0.0, emitter_tolerance = 0.0;
      if (hit.face >= 0 && view.mesh().normal(hit.face).dot(cr.direction_scene) < 0.0) {
        const auto tri = view.mesh().triangle(hit.face);
        const double w[3] = {1.0 - hit.u - hit.v, hit.u, hit.v};
        std::vector<double> r(bins, 0.0);
        for (int i = 0; i < bins; ++i) {
          for (int k = 0; k < 3; ++k) r[i] += w[k] * view.vertex_radiance(tri[k])[i];
          total += r[i] * view.grid().width_nm(i);
        }
        xyz = rest.reflected_xyz(r, 1.0);
        if (const Spectrum* e = view.emission(hit.face)) {
          const Eigen::Vector3d g = luminous_efficacy * shifted_cmf_integral(*e, 1.0);
          xyz += g;
          total += rest.emission_total(*e);
          emitter_tolerance = 1e-5 * g.maxCoeff();
        }
        ++lit;
      }
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(full.xyz[3 * p + c], xyz[c], tolerance * xyz[c] + emitter_tolerance)
            << "pixel " << x << "," << y;
      EXPECT_NEAR(full.total[p], total, tolerance * total) << "pixel " << x << "," << y;
    }
  EXPECT_GT(lit, camera.width() * camera.height() / 2);
  for (ViewMode mode : {ViewMode::Geometry, ViewMode::Doppler, ViewMode::Searchlight,
                        ViewMode::Chang1996}) {
    options.mode = mode;
    const RenderedImage other = render(view, camera, options);
    for (size_t k = 0; k < full.xyz.size(); ++k)
      ASSERT_NEAR(other.xyz[k], full.xyz[k], 2 * tolerance * full.xyz[k]) << to_string(mode);
    for (size_t k = 0; k < full.total.size(); ++k)
      ASSERT_NEAR(other.total[k], full.total[k], 2 * tolerance * full.total[k]) << to_string(mode);
  }
}

/// An enclosing sphere (inward faces) that is a 5000 K blackbody and reflects nothing.
Solution blackbody_enclosure(double temperature_k) {
  Material m;
  m.name = "blackbody";
  m.emission = Spectrum::blackbody(temperature_k);
  std::vector<Surface> surfaces;
  surfaces.push_back(test::surface(make_sphere(Eigen::Vector3d::Zero(), 5.0, 1.0, true), 0, 0.0));
  return hand_solution(test::make_scene(std::move(surfaces), {m}),
                       WavelengthGrid::for_max_beta(0.9, 64), false);
}

TEST(Renderer, MovingObserverSeesPlanckAtTOverD) {
  constexpr double temperature = 5000.0;
  const Solution solution = blackbody_enclosure(temperature);
  const SceneView view(solution);
  ShadingOptions options;
  for (double nm = 360.0; nm <= 830.0; nm += 47.0) options.spectral_nm.push_back(nm);
  options.spectral_nm.push_back(830.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  const Eigen::Vector3d side = axis.cross(Eigen::Vector3d::UnitZ()).normalized();
  for (double speed : {0.5, 0.9}) {
    // Head-on, sideways, oblique ahead (45 deg) and oblique behind (120 deg) of the motion.
    for (double angle_deg : {0.0, 90.0, 45.0, 120.0}) {
      const double a = angle_deg * std::numbers::pi / 180.0;
      CameraSpec spec;
      spec.position_m = Eigen::Vector3d(0.3, -0.2, 0.1);
      spec.beta = speed * axis;
      spec.forward = std::cos(a) * axis + std::sin(a) * side;
      spec.up = axis.cross(side);
      spec.vertical_fov_deg = 50.0;
      spec.width = 9;
      spec.height = 7;
      const Camera camera(spec);
      const RenderedImage image = render(view, camera, options);
      const size_t channels = options.spectral_nm.size();
      for (int y = 0; y < spec.height; ++y)
        for (int x = 0; x < spec.width; ++x) {
          const size_t p = static_cast<size_t>(y) * spec.width + x;
          const CameraRay cr = camera.sample(x, y, 0);
          // D from the scene-frame photon direction k = -d (Eq. 6), independent of the camera.
          const double gamma = 1.0 / std::sqrt(1.0 - speed * speed);
          const double d = 1.0 / (gamma * (1.0 + spec.beta.dot(cr.direction_scene)));
          ASSERT_NEAR(cr.doppler, d, 1e-12 * d);
          for (size_t k = 0; k < channels; ++k) {
            const double want = planck_radiance(options.spectral_nm[k], temperature / d);
            // The 0.1%; the renderer's actual error is float storage (6e-8).
            EXPECT_NEAR(image.spectral[channels * p + k], want, 1e-3 * want)
                << "beta " << speed << " angle " << angle_deg << " nm " << options.spectral_nm[k];
          }
          // Colour: a blackbody of T / D (exact quadrature, relative error < 1e-10), to the
          // emission table's tolerance 1e-5 of the colour's size plus float storage.
          const Eigen::Vector3d want = spectrum_xyz(Spectrum::blackbody(temperature / d));
          for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(image.xyz[3 * p + c], want[c], (1e-5 + 2 * float_eps) * want.maxCoeff());
        }
      // The Shader on its own (as `relrad probe` uses it), along the image centre.
      Shader shader(view, speed, options);
      Ray ray;
      ray.origin = spec.position_m.cast<float>();
      const Eigen::Vector3d d_scene = camera.aberration().view_to_scene(camera.forward());
      ray.direction = d_scene.cast<float>();
      const double d = camera.aberration().doppler_for_view(camera.forward());
      const Sample s = shader.shade(view.engine().closest_hit(ray), d_scene, d);
      for (size_t k = 0; k < channels; ++k) {
        const double want = planck_radiance(options.spectral_nm[k], temperature / d);
        EXPECT_NEAR(s.spectral[k], want, 1e-3 * want);
      }
    }
  }
}

/// Apparent angular radius a' of a sphere of angular radius a straight ahead, seen while
/// moving toward it at beta (negative: away): cos a' = (cos a + beta) / (1 + beta cos a).
TEST(Renderer, ApparentSphereRadiusFollowsAberration) {
  constexpr double radius = 1.0, distance = 4.0;
  Material glow;
  glow.name = "glow";
  glow.emission = Spectrum::uniform(1.0);
  std::vector<Surface> surfaces;
  // Edge 0.03 m: the inscribed polyhedron's silhouette is inside the sphere by at most
  // e^2 / (8 R) = 1.1e-4 R, 0.013 px at the 120 px radius below.
  surfaces.push_back(test::surface(
      make_sphere(Eigen::Vector3d(0, 0, distance), radius, 0.03, false), 0, 0.0));
  const Solution solution = hand_solution(test::make_scene(std::move(surfaces), {glow}),
                                          WavelengthGrid::for_max_beta(0.9, 16), false);
  const SceneView view(solution);
  ShadingOptions options;
  options.mode = ViewMode::Geometry;  // aberration only: a uniform disc
  const double cos_a = std::sqrt(1.0 - radius * radius / (distance * distance));
  for (double beta : {0.0, 0.5, 0.9, -0.5}) {
    const double cos_ap = (cos_a + beta) / (1.0 + beta * cos_a);
    const double tan_ap = std::sqrt(1.0 - cos_ap * cos_ap) / cos_ap;
    // Film: the disc's expected radius is 120 px; 9 rows, the middle one through its centre.
    constexpr double expected_px = 120.0;
    CameraSpec spec;
    spec.beta = Eigen::Vector3d(0, 0, beta);
    spec.forward = Eigen::Vector3d::UnitZ();
    spec.width = 2 * static_cast<int>(expected_px) + 40;
    spec.height = 9;
    const double per_pixel = tan_ap / expected_px;  // image-plane units per pixel
    spec.vertical_fov_deg = 2.0 * std::atan(0.5 * spec.height * per_pixel) * 180.0 / std::numbers::pi;
    spec.samples_per_pixel = 16;  // stratified: coverage of an edge to about 1/16 px
    const Camera camera(spec);
    const RenderedImage image = render(view, camera, options);
    const int row = spec.height / 2;
    const double centre_x = 0.5 * spec.width;
    auto luminance = [&](int x) { return image.xyz[3 * (static_cast<size_t>(row) * spec.width + x) + 1]; };
    const double inside = luminance(spec.width / 2);
    ASSERT_GT(inside, 0.0);
    // Where coverage crosses 1/2, by linear interpolation between pixel centres.
    auto crossing = [&](int from, int step) {
      for (int x = from; x + step >= 0 && x + step < spec.width; x += step) {
        const double c0 = luminance(x) / inside, c1 = luminance(x + step) / inside;
        if (c0 >= 0.5 && c1 < 0.5) return x + 0.5 + step * (c0 - 0.5) / (c0 - c1);
      }
      return -1.0;
    };
    const double right = crossing(spec.width / 2, 1) - centre_x;
    const double left = centre_x - crossing(spec.width / 2, -1);
    const double predicted = tan_ap / per_pixel;
    EXPECT_NEAR(right, predicted, 1.0) << "beta " << beta;
    EXPECT_NEAR(left, predicted, 1.0) << "beta " << beta;
  }
}

TEST(Renderer, FullOverChangTotalIsDopplerToMinusThree) {
  const Solution solution = cornell_solution();
  const SceneView view(solution);
  const Camera camera(cornell_camera(0.6 * Eigen::Vector3d(0.3, 0.2, 1.0).normalized()));
  ShadingOptions options;
  const RenderedImage full = render(view, camera, options);
  options.mode = ViewMode::Chang1996;
  const RenderedImage chang = render(view, camera, options);
  int compared = 0;
  for (int y = 0; y < camera.height(); ++y)
    for (int x = 0; x < camera.width(); ++x) {
      const size_t p = static_cast<size_t>(y) * camera.width() + x;
      if (chang.total[p] == 0.0f) continue;
      const double d = camera.sample(x, y, 0).doppler;
      // Two float-stored totals and the D powers in double: 4 float roundoffs.
      EXPECT_NEAR(full.total[p] / chang.total[p], std::pow(d, -3.0), 4 * float_eps * std::pow(d, -3.0));
      ++compared;
    }
  // Moving into the box crowds it toward the centre of the view: about a fifth of the film.
  EXPECT_GT(compared, camera.width() * camera.height() / 8);
}

TEST(Renderer, ImageIsBitwiseIndependentOfThreadCount) {
  const Solution solution = cornell_solution();
  const SceneView view(solution);
  CameraSpec spec = cornell_camera(0.7 * Eigen::Vector3d(-0.4, 0.3, 1.0).normalized(), 61, 43);
  spec.samples_per_pixel = 3;
  const Camera camera(spec);
  ShadingOptions options;
  options.spectral_nm = {450.0, 550.0, 650.0};
  options.sky = Spectrum::blackbody(3000.0);
  std::vector<RenderedImage> images;
  // TBB caps workers at the core count unless raised: allow 8 for the 8-thread arena.
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 8);
  for (int threads : {1, 2, 8}) {
    tbb::task_arena arena(threads);
    images.push_back(arena.execute([&] { return render(view, camera, options); }));
  }
  for (size_t k = 1; k < images.size(); ++k) {
    EXPECT_EQ(images[k].xyz, images[0].xyz);
    EXPECT_EQ(images[k].total, images[0].total);
    EXPECT_EQ(images[k].spectral, images[0].spectral);
  }
}

TEST(Renderer, BetaBeyondTheGridThrowsUnlessTruncating) {
  Solution solution = hand_solution(test::cornell_scene(0.1, 8), WavelengthGrid::for_max_beta(0.5, 32));
  const SceneView view(solution);
  ASSERT_NEAR(view.grid().max_beta_supported(), 0.5, 1e-6);
  ShadingOptions options;
  // Looking ahead at 0.8c: D = 1/3 at the centre, below the grid's 0.577.
  const Camera fast(cornell_camera(Eigen::Vector3d(0, 0, 0.8), 16, 12));
  try {
    render(view, fast, options);
    ADD_FAILURE() << "no WavelengthRangeError";
  } catch (const WavelengthRangeError& e) {
    EXPECT_NE(std::string(e.what()).find("max_beta_supported"), std::string::npos) << e.what();
  }
  const Camera slow(cornell_camera(Eigen::Vector3d(0, 0, 0.45), 16, 12));
  EXPECT_NO_THROW(render(view, slow, options));
  options.truncate = true;
  EXPECT_NO_THROW(render(view, fast, options));
}

/// Area of the convex polygon (film pixels) inside the pixel [x, x+1] x [y, y+1]
/// (Sutherland-Hodgman clipping, then the shoelace formula): the exact pixel coverage.
double pixel_coverage(std::vector<Eigen::Vector2d> polygon, int x, int y) {
  const auto clip = [&](int axis, double bound, bool keep_below) {
    std::vector<Eigen::Vector2d> out;
    const auto inside = [&](const Eigen::Vector2d& p) { return keep_below ? p[axis] <= bound : p[axis] >= bound; };
    for (size_t i = 0; i < polygon.size(); ++i) {
      const Eigen::Vector2d& a = polygon[i];
      const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
      if (inside(a)) out.push_back(a);
      if (inside(a) != inside(b)) out.push_back(a + (b - a) * ((bound - a[axis]) / (b[axis] - a[axis])));
    }
    polygon = out;
  };
  clip(0, x, false), clip(0, x + 1.0, true), clip(1, y, false), clip(1, y + 1.0, true);
  double twice_area = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    twice_area += a.x() * b.y() - a.y() * b.x();
  }
  return std::abs(0.5 * twice_area);
}

/// RMS, over the pixels a silhouette edge crosses, of the rendered coverage (luminance over the
/// inside luminance) minus the exact one, for a uniform emitting square tilted 20 degrees in the
/// image and seen at rest: how ragged its edges are at spp samples per pixel.
double silhouette_rms_error(int spp) {
  Material glow;
  glow.name = "glow";
  glow.emission = Spectrum::uniform(1.0);
  // Camera at the origin looking along +z (right = -x); the square at z = 2 faces it
  // (u x v = -z), 1 m a side, turned by 20 degrees about the view axis.
  const double a = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d u(-std::sin(a), std::cos(a), 0.0), v(std::cos(a), std::sin(a), 0.0);
  const Eigen::Vector3d corner = Eigen::Vector3d(0, 0, 2) - 0.5 * u - 0.5 * v;
  std::vector<Surface> surfaces;
  surfaces.push_back(test::surface(make_rectangle(corner, u, v), 0, 0.0));
  const Solution solution = hand_solution(test::make_scene(std::move(surfaces), {glow}),
                                          WavelengthGrid::for_max_beta(0.5, 8), false);
  const SceneView view(solution);
  CameraSpec spec;
  spec.width = 64;
  spec.height = 48;
  spec.samples_per_pixel = spp;
  spec.seed = 7;
  const Camera camera(spec);
  const RenderedImage image = render(view, camera, ShadingOptions{});
  std::vector<Eigen::Vector2d> film;
  for (const Eigen::Vector3d& p :
       std::array<Eigen::Vector3d, 4>{corner, corner + u, corner + u + v, corner + v})
    film.push_back(*camera.project(p.normalized()));
  const auto luminance = [&](int x, int y) { return image.xyz[3 * (size_t(y) * spec.width + x) + 1]; };
  const double inside = luminance(spec.width / 2, spec.height / 2);
  double sum = 0.0;
  int edge_pixels = 0;
  for (int y = 0; y < spec.height; ++y)
    for (int x = 0; x < spec.width; ++x) {
      const double exact = pixel_coverage(film, x, y);
      if (exact < 1e-9 || exact > 1.0 - 1e-9) continue;
      sum += std::pow(luminance(x, y) / inside - exact, 2);
      ++edge_pixels;
    }
  EXPECT_GT(edge_pixels, 100);  // four edges of about 33 px
  return std::sqrt(sum / edge_pixels);
}

TEST(Renderer, DefaultSamplesPerPixelGiveCleanSilhouettes) {
  // The bound of view/camera.hpp: a straight edge crosses at most 2 sqrt(n) - 1 of the n
  // strata, each a coverage error of variance <= 1/4: RMS <= sqrt(2 sqrt(n) - 1) / (2 n).
  const int n = default_samples_per_pixel;
  const double bound = std::sqrt(2.0 * std::sqrt(n) - 1.0) / (2.0 * n);
  const double at_default = silhouette_rms_error(n), at_one = silhouette_rms_error(1);
  EXPECT_LT(at_default, bound) << "default " << n << " spp";
  // One sample per pixel is the ragged edge the default replaces: each edge pixel is 0 or 1.
  EXPECT_GT(at_one, 3 * bound);
}

}  // namespace
}  // namespace relrad
