#include "view/renderer.hpp"

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "view/emission_xyz_table.hpp"
#include "view/observed_radiance.hpp"
#include "view/reflected_xyz_table.hpp"

namespace relrad {

struct Shader::Impl {
  const SceneView& view;
  ShadingOptions options;
  ObservedRadiance observed;
  ReflectedXyzTable reflected_table;
  std::map<const Spectrum*, EmissionXyzTable> emission_tables;
  std::optional<EmissionXyzTable> sky_table;
  std::map<const Spectrum*, double> emission_totals;
  double sky_total = 0.0;

  Impl(const SceneView& v, double d_min, double d_max, const ShadingOptions& o)
      : view(v), options(o), observed(v.grid(), o.mode, o.truncate),
        reflected_table(observed, d_min, d_max) {
    for (const Material& m : view.solution().scene.materials) {
      if (!m.emission) continue;
      emission_tables.emplace(&*m.emission, EmissionXyzTable(*m.emission, d_min, d_max));
      emission_totals[&*m.emission] = observed.emission_total(*m.emission);
    }
    if (options.sky) {
      sky_table.emplace(*options.sky, d_min, d_max);
      sky_total = observed.emission_total(*options.sky);
    }
  }

  void add_emission(const Spectrum& e, const EmissionXyzTable& table, double total, double d,
                    Sample& s) const {
    s.xyz += observed.emission_xyz(e, d, &table);
    s.total += total_factor(observed.law(), d) * total;
    for (size_t k = 0; k < options.spectral_nm.size(); ++k) {
      RayRadiance ray{{}, &e, &table};
      s.spectral[k] += observed.spectral(ray, d, options.spectral_nm[k]);
    }
  }
};

Shader::Shader(const SceneView& view, double speed, const ShadingOptions& options) {
  // D ranges over [gamma (1 - b), gamma (1 + b)] across all directions; a small margin keeps
  // rounding at the extremes inside the tables.
  double gamma = 1.0 / std::sqrt(1.0 - speed * speed);
  double d_min = gamma * (1.0 - speed) * (1.0 - 1e-9);
  double d_max = gamma * (1.0 + speed) * (1.0 + 1e-9);
  m_impl = std::make_unique<Impl>(view, d_min, d_max, options);
}

Shader::~Shader() = default;

bool Shader::serves(double doppler) const { return m_impl->reflected_table.usable(doppler); }

void Shader::fail_range(double doppler) const { m_impl->observed.check_range(doppler); }

Sample Shader::shade(const Hit& hit, const Eigen::Vector3d& direction_scene, double d) const {
  const Impl& m = *m_impl;
  Sample s;
  s.spectral.assign(m.options.spectral_nm.size(), 0.0);
  if (hit.face < 0) {
    if (m.options.sky) m.add_emission(*m.options.sky, *m.sky_table, m.sky_total, d, s);
    return s;
  }
  // Surfaces are one-sided: seen from behind (the ray runs along the normal) they are black.
  if (m.view.mesh().normal(hit.face).dot(direction_scene) >= 0.0) return s;
  if (!serves(d)) fail_range(d);
  const int bins = m.view.bins();
  float radiance[512];
  std::vector<float> heap;
  float* r = radiance;
  if (bins > 512) {
    heap.resize(bins);
    r = heap.data();
  }
  m.view.reflected_radiance(hit.face, hit.u, hit.v, r);
  s.xyz = m.reflected_table.xyz(r, d);
  s.total = total_factor(m.observed.law(), d) * m.view.reflected_total(hit.face, hit.u, hit.v);
  if (!m.options.spectral_nm.empty()) {
    std::vector<double> binned(r, r + bins);
    RayRadiance ray{binned, nullptr, nullptr};
    for (size_t k = 0; k < m.options.spectral_nm.size(); ++k)
      s.spectral[k] = m.observed.spectral(ray, d, m.options.spectral_nm[k]);
  }
  if (const Spectrum* e = m.view.emission(hit.face))
    m.add_emission(*e, m.emission_tables.at(e), m.emission_totals.at(e), d, s);
  return s;
}

namespace {

Ray scene_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  Ray ray;
  ray.origin = origin.cast<float>();
  ray.direction = direction.cast<float>();
  return ray;
}

}  // namespace

RenderedImage render(const SceneView& view, const Camera& camera, const ShadingOptions& options,
                     const std::function<void(double)>& progress) {
  Shader shader(view, camera.aberration().speed(), options);
  RenderedImage image;
  image.width = camera.width();
  image.height = camera.height();
  image.spectral_nm = options.spectral_nm;
  const size_t pixels = static_cast<size_t>(image.width) * image.height;
  const size_t channels = options.spectral_nm.size();
  image.xyz.assign(3 * pixels, 0.0f);
  image.total.assign(pixels, 0.0f);
  image.spectral.assign(channels * pixels, 0.0f);
  const Eigen::Vector3d origin = camera.spec().position_m;
  const int spp = camera.samples_per_pixel();
  std::atomic<int> rows_done{0};
  std::atomic<bool> out_of_range{false};
  std::atomic<double> bad_doppler{1.0};

  tbb::parallel_for(tbb::blocked_range<int>(0, image.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      if (out_of_range.load(std::memory_order_relaxed)) return;
      for (int x = 0; x < image.width; ++x) {
        Sample sum;
        sum.spectral.assign(channels, 0.0);
        for (int k = 0; k < spp; ++k) {
          CameraRay cr = camera.sample(x, y, k);
          Hit hit = view.engine().closest_hit(scene_ray(origin, cr.direction_scene));
          if (hit.face >= 0 && !shader.serves(cr.doppler) &&
              view.mesh().normal(hit.face).dot(cr.direction_scene) < 0.0) {
            bad_doppler = cr.doppler;
            out_of_range = true;
            return;
          }
          Sample s = shader.shade(hit, cr.direction_scene, cr.doppler);
          sum.xyz += s.xyz;
          sum.total += s.total;
          for (size_t c = 0; c < channels; ++c) sum.spectral[c] += s.spectral[c];
        }
        const size_t p = static_cast<size_t>(y) * image.width + x;
        for (int c = 0; c < 3; ++c) image.xyz[3 * p + c] = static_cast<float>(sum.xyz[c] / spp);
        image.total[p] = static_cast<float>(sum.total / spp);
        for (size_t c = 0; c < channels; ++c)
          image.spectral[channels * p + c] = static_cast<float>(sum.spectral[c] / spp);
      }
      int done = ++rows_done;
      if (progress) progress(static_cast<double>(done) / image.height);
    }
  });
  if (out_of_range) shader.fail_range(bad_doppler);
  return image;
}

}  // namespace relrad
