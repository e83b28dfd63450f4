#include "radiosity/exit_rays.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <numeric>

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/form_factor.hpp"

namespace relrad {

namespace {

// side x side stratified cosine-distributed rays from element i, each from its own stratum of
// the triangle: the rays of (seed, element, ray) whatever the thread.
std::vector<Ray> cosine_rays(const PatchMesh& mesh, int i, int side, std::uint64_t seed) {
  const Eigen::Vector3d n = mesh.normal(i);
  const Eigen::Vector3d t = n.unitOrthogonal(), b = n.cross(t);
  const auto tri = mesh.triangle(i);
  std::vector<Ray> batch(side * side);
  for (int k = 0; k < side * side; ++k) {
    const auto u = [&](int c) { return hash_uniform(seed ^ 0x5eedULL, i, k, c); };
    const double u1 = (k / side + u(0)) / side, u2 = (k % side + u(1)) / side;
    const double r = std::sqrt(u1), phi = 2.0 * std::numbers::pi * u2;
    const Eigen::Vector3d dir = r * std::cos(phi) * t + r * std::sin(phi) * b +
                                std::sqrt(std::max(0.0, 1.0 - u1)) * n;
    const Eigen::Vector3d p = sample_triangle_stratum(mesh.point(tri[0]), mesh.point(tri[1]),
                                                      mesh.point(tri[2]), k, u(2), u(3));
    batch[k].origin = p.cast<float>();
    batch[k].direction = dir.cast<float>();
    batch[k].t_near = 1e-6f;
    batch[k].ignore0 = i;
  }
  return batch;
}

// Whether a ray that hit a face met its back side (the face's normal along the ray).
bool ends_on_back(const PatchMesh& mesh, const Ray& ray, const Hit& hit) {
  return mesh.normal(hit.face).dot(ray.direction.cast<double>()) > 0.0;
}

}  // namespace

// Lamps get more rays than the rest: 16 rays on the Cornell lamp's 70 patches gave an escaped
// fraction of 0.203 instead of 0.187, a 2 % energy error.
Exits exit_fractions(const PatchMesh& mesh, const RayEngine& engine, int rays,
                     std::span<const double> power, std::uint64_t seed, int max_rays) {
  const double total = std::max(std::accumulate(power.begin(), power.end(), 0.0), 1e-300);
  const double budget = static_cast<double>(std::max(rays, 1)) * mesh.face_count();
  Exits out{std::vector<double>(mesh.face_count(), 0.0),
            std::vector<double>(mesh.face_count(), 0.0)};
  tbb::parallel_for(0, mesh.face_count(), [&](int i) {
    const double want = std::clamp(budget * power[i] / total, static_cast<double>(rays),
                                   static_cast<double>(std::max(rays, max_rays)));
    const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(want))));
    const std::vector<Ray> batch = cosine_rays(mesh, i, side, seed);
    std::vector<Hit> hit(batch.size());
    engine.closest_hit(batch, hit);
    int escaped = 0, back = 0;
    for (std::size_t k = 0; k < batch.size(); ++k) {
      if (hit[k].face < 0) ++escaped;
      else if (ends_on_back(mesh, batch[k], hit[k])) ++back;
    }
    out.escape[i] = static_cast<double>(escaped) / batch.size();
    out.back[i] = static_cast<double>(back) / batch.size();
  });
  return out;
}

double RayReach::open(int i, double d_m) const {
  const float* d = &distance_m[static_cast<std::size_t>(i) * per];
  // Closed: ending at or before d_m (a back side's 0 always). Farther, or escaped (+inf): open.
  const float* end = std::upper_bound(d, d + per, static_cast<float>(d_m));
  return static_cast<double>(d + per - end) / per;
}

RayReach ray_reach(const PatchMesh& mesh, const RayEngine& engine, int rays, std::uint64_t seed) {
  const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(std::max(rays, 1)))));
  RayReach out;
  out.per = side * side;
  out.distance_m.assign(static_cast<std::size_t>(out.per) * mesh.face_count(), 0.0f);
  tbb::parallel_for(0, mesh.face_count(), [&](int i) {
    const std::vector<Ray> batch = cosine_rays(mesh, i, side, seed);
    std::vector<Hit> hit(batch.size());
    engine.closest_hit(batch, hit);
    float* d = &out.distance_m[static_cast<std::size_t>(i) * out.per];
    for (int k = 0; k < out.per; ++k) {
      if (hit[k].face < 0) d[k] = std::numeric_limits<float>::infinity();
      else if (ends_on_back(mesh, batch[k], hit[k])) d[k] = 0.0f;
      else d[k] = hit[k].t;  // unit directions: t in m
    }
    std::sort(d, d + out.per);
  });
  return out;
}

std::vector<double> open_fractions(const RayReach& reach, double covered_m) {
  std::vector<double> out(reach.per > 0 ? reach.distance_m.size() / reach.per : 0);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = reach.open(static_cast<int>(i), covered_m);
  return out;
}

}  // namespace relrad
