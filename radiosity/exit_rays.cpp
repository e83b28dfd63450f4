#include "radiosity/exit_rays.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/form_factor.hpp"

namespace relrad {

// Lamps get more rays than the rest: 16 rays on the Cornell lamp's 70 patches gave an escaped
// fraction of 0.203 instead of 0.187, a 2 % energy error.
Exits exit_fractions(const PatchMesh& mesh, const RayEngine& engine, int rays,
                     std::span<const double> power, std::uint64_t seed, int max_rays,
                     double near_m) {
  const double total = std::max(std::accumulate(power.begin(), power.end(), 0.0), 1e-300);
  const double budget = static_cast<double>(std::max(rays, 1)) * mesh.face_count();
  Exits out{std::vector<double>(mesh.face_count(), 0.0),
            std::vector<double>(mesh.face_count(), 0.0),
            std::vector<double>(mesh.face_count(), 0.0)};
  tbb::parallel_for(0, mesh.face_count(), [&](int i) {
    const double want = std::clamp(budget * power[i] / total, static_cast<double>(rays),
                                   static_cast<double>(std::max(rays, max_rays)));
    const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(want))));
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
    std::vector<Hit> hit(batch.size());
    engine.closest_hit(batch, hit);
    int escaped = 0, back = 0, near = 0;
    for (std::size_t k = 0; k < batch.size(); ++k) {
      if (hit[k].face < 0) ++escaped;
      else if (mesh.normal(hit[k].face).dot(batch[k].direction.cast<double>()) > 0.0) ++back;
      else if (hit[k].t < near_m) ++near;  // unit directions: t in m
    }
    out.escape[i] = static_cast<double>(escaped) / batch.size();
    out.back[i] = static_cast<double>(back) / batch.size();
    out.near[i] = static_cast<double>(near) / batch.size();
  });
  return out;
}

/// From `rays` stratified rays per element (LinkTransport's open_fraction): those ending on a
/// back side or within covered_m are the closed part.
std::vector<double> open_fractions(const PatchMesh& mesh, const RayEngine& engine, int rays,
                                   std::uint64_t seed, double covered_m) {
  const std::vector<double> uniform(mesh.face_count(), 1.0);
  const Exits exits = exit_fractions(mesh, engine, rays, uniform, seed ^ 0x09e4ULL, rays, covered_m);
  std::vector<double> out(mesh.face_count());
  for (int i = 0; i < mesh.face_count(); ++i) out[i] = 1.0 - exits.back[i] - exits.near[i];
  return out;
}


}  // namespace relrad
