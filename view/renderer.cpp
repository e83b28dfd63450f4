#include "view/renderer.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "view/emission_xyz_table.hpp"
#include "view/observed_radiance.hpp"
#include "view/reflected_xyz_table.hpp"

namespace relrad {

namespace {

/// Side of a tile (the unit of parallel work) and of a ray packet, in pixels. A 4 x 4 block at
/// 1 spp fills one 16-wide Embree packet with coherent rays.
constexpr int tile_side = 16;
constexpr int packet_side = 4;

/// D^-n for a small integer n >= 0 by repeated multiplication (std::pow costs more per pixel).
double inverse_power(double d, int n) {
  double p = 1.0;
  for (int i = 0; i < n; ++i) p *= d;
  return 1.0 / p;
}

/// Sums of one pixel's samples; spectral points at spectral_nm.size() doubles (or nothing).
struct Accumulator {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  double total = 0.0;
  double* spectral = nullptr;
};

/// Per-task buffers, so that shading allocates nothing per sample.
struct Scratch {
  std::vector<float> radiance;   // bins, the interpolated reflected radiance
  std::vector<double> binned;    // bins, the same as doubles for spectral queries
  std::vector<double> spectral;  // spectral_nm.size(), one pixel's sums
  std::vector<Ray> rays;
  std::vector<Hit> hits;
  std::vector<CameraRay> camera_rays;
  Scratch(int bins, size_t channels)
      : radiance(bins), binned(channels ? bins : 0), spectral(channels) {}
};

}  // namespace

struct Shader::Impl {
  const SceneView& view;
  ShadingOptions options;
  ObservedRadiance observed;
  ReflectedXyzTable reflected_table;
  /// Per material index: the colour table and total radiance of its emission, if it emits.
  std::vector<std::optional<EmissionXyzTable>> emission_tables;
  std::vector<double> emission_totals;
  std::optional<EmissionXyzTable> sky_table;
  double sky_total = 0.0;

  Impl(const SceneView& v, double d_min, double d_max, const ShadingOptions& o)
      : view(v), options(o), observed(v.grid(), o.mode, o.truncate),
        reflected_table(observed, d_min, d_max) {
    const auto& materials = view.solution().scene.materials;
    emission_tables.resize(materials.size());
    emission_totals.assign(materials.size(), 0.0);
    for (size_t i = 0; i < materials.size(); ++i) {
      if (!materials[i].emission) continue;
      emission_tables[i].emplace(*materials[i].emission, d_min, d_max);
      emission_totals[i] = observed.emission_total(*materials[i].emission);
    }
    if (options.sky) {
      sky_table.emplace(*options.sky, d_min, d_max);
      sky_total = observed.emission_total(*options.sky);
    }
  }

  void add_emission(const EmissionXyzTable& table, double total, double d,
                    Accumulator& out) const {
    out.xyz += observed.emission_xyz(table.emission(), d, &table);
    out.total += inverse_power(d, observed.law().total_power) * total;
    if (!out.spectral) return;
    const RayRadiance ray{{}, &table.emission(), &table};
    for (size_t k = 0; k < options.spectral_nm.size(); ++k)
      out.spectral[k] += observed.spectral(ray, d, options.spectral_nm[k]);
  }

  /// Add one sample's observed radiance to out. Returns false, adding nothing, if a visible
  /// surface needs scene wavelengths the grid lacks (and the mode does not truncate).
  bool shade(const Hit& hit, const Eigen::Vector3d& direction_scene, double d, Scratch& scratch,
             Accumulator& out) const {
    if (hit.face < 0) {
      if (sky_table) add_emission(*sky_table, sky_total, d, out);
      return true;
    }
    // Surfaces are one-sided: seen from behind (the ray runs along the normal) they are black.
    if (view.mesh().normal(hit.face).dot(direction_scene) >= 0.0) return true;
    const ReflectedXyzTable::Lookup at = reflected_table.locate(d);
    if (!at.usable) return false;
    const auto [va, vb, vc] = view.mesh().triangle(hit.face);
    out.xyz += reflected_table.xyz(view.vertex_radiance(va), view.vertex_radiance(vb),
                                   view.vertex_radiance(vc), 1.0f - hit.u - hit.v, hit.u,
                                   hit.v, at);
    out.total += inverse_power(d, observed.law().total_power) *
                 view.reflected_total(hit.face, hit.u, hit.v);
    if (out.spectral) {
      float* r = scratch.radiance.data();
      view.reflected_radiance(hit.face, hit.u, hit.v, r);
      std::copy(r, r + view.bins(), scratch.binned.begin());
      const RayRadiance ray{scratch.binned, nullptr, nullptr};
      for (size_t k = 0; k < options.spectral_nm.size(); ++k)
        out.spectral[k] += observed.spectral(ray, d, options.spectral_nm[k]);
    }
    const int material = view.mesh().material(hit.face);
    if (emission_tables[material])
      add_emission(*emission_tables[material], emission_totals[material], d, out);
    return true;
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
  Scratch scratch(m_impl->view.bins(), m_impl->options.spectral_nm.size());
  Sample s;
  s.spectral.assign(m_impl->options.spectral_nm.size(), 0.0);
  Accumulator sum;
  sum.spectral = s.spectral.empty() ? nullptr : s.spectral.data();
  if (!m_impl->shade(hit, direction_scene, d, scratch, sum)) fail_range(d);
  s.xyz = sum.xyz;
  s.total = sum.total;
  return s;
}

namespace {

/// The film's tiles, row-major; tile t covers pixels [x0, x1) x [y0, y1).
struct TileGrid {
  int width, height, columns, count;
  TileGrid(int w, int h)
      : width(w), height(h), columns((w + tile_side - 1) / tile_side),
        count(columns * ((h + tile_side - 1) / tile_side)) {}
};

/// Camera rays of the 4 x 4 block at (bx, by) (clipped to the film), pixel-major then sample.
void block_rays(const Camera& camera, int bx, int by, Scratch& s) {
  const Eigen::Vector3f origin = camera.spec().position_m.cast<float>();
  const int spp = camera.samples_per_pixel();
  s.rays.clear();
  s.camera_rays.clear();
  for (int y = by; y < std::min(by + packet_side, camera.height()); ++y)
    for (int x = bx; x < std::min(bx + packet_side, camera.width()); ++x)
      for (int k = 0; k < spp; ++k) {
        const CameraRay cr = camera.sample(x, y, k);
        Ray ray;
        ray.origin = origin;
        ray.direction = cr.direction_scene.cast<float>();
        s.rays.push_back(ray);
        s.camera_rays.push_back(cr);
      }
  s.hits.resize(s.rays.size());
}

/// Run block(bx, by, scratch) over every 4 x 4 block of every tile, tiles in parallel.
template <class Block>
void for_each_block(const Camera& camera, int bins, size_t channels, const Block& block,
                    const std::function<void()>& tile_done = {}) {
  const TileGrid tiles(camera.width(), camera.height());
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles.count), [&](const tbb::blocked_range<int>& r) {
    Scratch scratch(bins, channels);
    for (int t = r.begin(); t != r.end(); ++t) {
      const int x0 = (t % tiles.columns) * tile_side, y0 = (t / tiles.columns) * tile_side;
      for (int by = y0; by < std::min(y0 + tile_side, tiles.height); by += packet_side)
        for (int bx = x0; bx < std::min(x0 + tile_side, tiles.width); bx += packet_side)
          if (!block(bx, by, scratch)) return;
      if (tile_done) tile_done();
    }
  });
}

}  // namespace

RenderedImage render(const SceneView& view, const Camera& camera, const ShadingOptions& options,
                     const std::function<void(double)>& progress) {
  Shader shader(view, camera.aberration().speed(), options);
  const Shader::Impl& impl = *shader.m_impl;
  RenderedImage image;
  image.width = camera.width();
  image.height = camera.height();
  image.spectral_nm = options.spectral_nm;
  const size_t pixels = static_cast<size_t>(image.width) * image.height;
  const size_t channels = options.spectral_nm.size();
  image.xyz.assign(3 * pixels, 0.0f);
  image.total.assign(pixels, 0.0f);
  image.spectral.assign(channels * pixels, 0.0f);
  const int spp = camera.samples_per_pixel();
  std::atomic<bool> out_of_range{false};
  std::atomic<double> bad_doppler{1.0};

  auto block = [&](int bx, int by, Scratch& s) {
    if (out_of_range.load(std::memory_order_relaxed)) return false;
    block_rays(camera, bx, by, s);
    view.engine().closest_hit(s.rays, s.hits);
    const int x1 = std::min(bx + packet_side, image.width);
    size_t k = 0;
    for (int y = by; y < std::min(by + packet_side, image.height); ++y)
      for (int x = bx; x < x1; ++x) {
        Accumulator sum;
        std::fill(s.spectral.begin(), s.spectral.end(), 0.0);
        sum.spectral = channels ? s.spectral.data() : nullptr;
        for (int j = 0; j < spp; ++j, ++k) {
          const CameraRay& cr = s.camera_rays[k];
          if (!impl.shade(s.hits[k], cr.direction_scene, cr.doppler, s, sum)) {
            bad_doppler = cr.doppler;
            out_of_range = true;
            return false;
          }
        }
        const size_t p = static_cast<size_t>(y) * image.width + x;
        for (int c = 0; c < 3; ++c) image.xyz[3 * p + c] = static_cast<float>(sum.xyz[c] / spp);
        image.total[p] = static_cast<float>(sum.total / spp);
        for (size_t c = 0; c < channels; ++c)
          image.spectral[channels * p + c] = static_cast<float>(s.spectral[c] / spp);
      }
    return true;
  };
  const int tile_count = TileGrid(image.width, image.height).count;
  std::atomic<int> tiles_done{0};
  // At most about 200 progress calls per image.
  const int report_every = std::max(1, tile_count / 200);
  auto tile_done = [&] {
    const int done = ++tiles_done;
    if (progress && (done % report_every == 0 || done == tile_count))
      progress(static_cast<double>(done) / tile_count);
  };
  for_each_block(camera, view.bins(), channels, block, tile_done);
  if (out_of_range) shader.fail_range(bad_doppler);
  return image;
}

long long cast_camera_rays(const SceneView& view, const Camera& camera) {
  std::atomic<long long> hits{0};
  auto block = [&](int bx, int by, Scratch& s) {
    block_rays(camera, bx, by, s);
    view.engine().closest_hit(s.rays, s.hits);
    long long n = 0;
    for (const Hit& h : s.hits) n += h.face >= 0;
    hits += n;
    return true;
  };
  for_each_block(camera, view.bins(), 0, block);
  return hits;
}

}  // namespace relrad
