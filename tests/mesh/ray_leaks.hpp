// Leak counting for closed, outward-facing meshes around the origin (test_ray_watertight.cpp and
// tests/bench/bench_rays.cpp). Six rays per sample, half of them aimed at a point exactly on an
// edge (or a vertex, see count_leaks) of a random patch (computed in double, so the float ray passes within about
// 1e-7 of it, where a non-watertight triangle test lets rays through both neighbours):
//   outside: from a sphere of radius outer_m, at a random point within inner_m of the centre
//            (inside the mesh) and at an edge point of a face turned towards the origin; a leak
//            is a miss, a hit beyond the aimed edge point, or a first hit on a back side;
//   inside:  from within inner_m, in a random direction and at an edge point; a leak is a miss
//            or a hit beyond the edge point;
//   segments: occluded() from outside to a point within inner_m, and to 1% past an edge point;
//            a leak is a segment reported unoccluded.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"

namespace relrad::test {

struct Leaks {
  long long rays = 0, outside = 0, inside = 0, segments = 0;
  Leaks operator+(const Leaks& o) const {
    return {rays + o.rays, outside + o.outside, inside + o.inside, segments + o.segments};
  }
  std::string summary() const {
    return std::to_string(rays) + " rays: " + std::to_string(outside) + " leaks from outside, " +
           std::to_string(inside) + " from inside, " + std::to_string(segments) + " segments";
  }
};

namespace detail {

inline Eigen::Vector3d unit_vector(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d d;
  do d = {normal(rng), normal(rng), normal(rng)};
  while (d.norm() < 1e-6);
  return d.normalized();
}

inline Eigen::Vector3d in_ball(std::mt19937_64& rng, double radius) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Vector3d p;
  do p = {unit(rng), unit(rng), unit(rng)};
  while (p.norm() > 1.0);
  return radius * p;
}

/// A point on an edge of face (its vertex with probability vertex_share), in double precision.
inline Eigen::Vector3d edge_point(const PatchMesh& mesh, int face, double vertex_share,
                                  std::mt19937_64& rng) {
  const auto t = mesh.triangle(face);
  const int k = static_cast<int>(rng() % 3);
  std::uniform_real_distribution<double> unit(0, 1);
  const double s = unit(rng) < vertex_share ? 0.0 : unit(rng);
  return (1.0 - s) * mesh.point(t[k]) + s * mesh.point(t[(k + 1) % 3]);
}

/// A point on an edge or a vertex (with probability vertex_share) of face through which a ray from `from`
/// enters the solid: every face around the point turned towards `from` (so a ray grazing a
/// crease, which touches the solid without entering, is not asked for). nullopt if there is
/// none on the edge drawn.
inline std::optional<Eigen::Vector3d> entering_point(const PatchMesh& patches, int face,
                                                     const Eigen::Vector3d& from,
                                                     double vertex_share,
                                                     std::mt19937_64& rng) {
  const TriMesh& mesh = patches.mesh();
  auto h = mesh.halfedge_handle(TriMesh::FaceHandle(face));
  for (unsigned k = rng() % 3; k > 0; --k) h = mesh.next_halfedge_handle(h);
  std::uniform_real_distribution<double> unit(0, 1);
  const bool vertex = unit(rng) < vertex_share;
  const double s = vertex ? 0.0 : unit(rng);
  const TriMesh::Point a = mesh.point(mesh.from_vertex_handle(h));
  const TriMesh::Point b = mesh.point(mesh.to_vertex_handle(h));
  const Eigen::Vector3d p((1 - s) * a[0] + s * b[0], (1 - s) * a[1] + s * b[1],
                          (1 - s) * a[2] + s * b[2]);
  const Eigen::Vector3d d = (p - from).normalized();
  auto facing = [&](TriMesh::FaceHandle f) {
    return f.is_valid() && patches.normal(f.idx()).dot(d) < -0.05;
  };
  if (!facing(TriMesh::FaceHandle(face))) return std::nullopt;
  if (vertex) {
    const auto v = mesh.from_vertex_handle(h);
    if (mesh.is_boundary(v)) return std::nullopt;
    for (TriMesh::FaceHandle f : mesh.vf_range(v))
      if (!facing(f)) return std::nullopt;
  } else if (!facing(mesh.face_handle(mesh.opposite_halfedge_handle(h)))) {
    return std::nullopt;
  }
  return p;
}

inline Ray make_ray(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double extend = 0.0) {
  Ray ray;
  ray.origin = from.cast<float>();
  const Eigen::Vector3d d = to - from;
  ray.direction = d.normalized().cast<float>();
  if (extend > 0.0) ray.t_far = static_cast<float>(d.norm() * extend);
  return ray;
}

/// Bad closest hit for a ray aimed at a point reach_m away (or 0: anywhere).
inline bool leaked(const PatchMesh& mesh, const Ray& ray, const Hit& hit, double reach_m,
                   bool check_side) {
  if (hit.face < 0) return true;
  if (reach_m > 0.0 && hit.t > reach_m * (1.0 + 1e-4) + 1e-6) return true;
  return check_side && mesh.normal(hit.face).dot(ray.direction.cast<double>()) > 0.0;
}

}  // namespace detail

/// Rays and leaks over `samples` samples (6 rays each), a share vertex_share of the aimed rays
/// at a vertex instead of a point along an edge, in chunks of 4096 with their own seeds,
/// so the count does not depend on the thread count.
inline Leaks count_leaks(const PatchMesh& mesh, const RayEngine& engine, double outer_m,
                         double inner_m, int samples, double vertex_share, std::uint64_t seed) {
  constexpr int chunk = 4096;
  const int chunks = (samples + chunk - 1) / chunk;
  auto work = [&](const tbb::blocked_range<int>& range, Leaks leaks) {
    for (int c = range.begin(); c < range.end(); ++c) {
      std::mt19937_64 rng(seed * 1'000'003 + static_cast<std::uint64_t>(c));
      const int n = std::min(chunk, samples - c * chunk);
      std::vector<Ray> rays, segments;
      std::vector<double> reach;
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d outside = outer_m * detail::unit_vector(rng);
        rays.push_back(detail::make_ray(outside, detail::in_ball(rng, inner_m)));
        reach.push_back(0.0);
        std::optional<Eigen::Vector3d> p;
        for (int attempt = 0; attempt < 64 && !p; ++attempt)
          p = detail::entering_point(mesh, static_cast<int>(rng() % mesh.face_count()), outside,
                                     vertex_share, rng);
        if (!p) p = detail::in_ball(rng, inner_m);  // (never needed on the meshes tested)
        rays.push_back(detail::make_ray(outside, *p));
        reach.push_back((*p - outside).norm());
        segments.push_back(detail::make_ray(outside, detail::in_ball(rng, inner_m), 1.0));
        segments.push_back(detail::make_ray(outside, *p, 1.01));
        const Eigen::Vector3d inside = detail::in_ball(rng, inner_m);
        rays.push_back(detail::make_ray(inside, inside + detail::unit_vector(rng)));
        reach.push_back(0.0);
        const Eigen::Vector3d q =
            detail::edge_point(mesh, static_cast<int>(rng() % mesh.face_count()), vertex_share, rng);
        rays.push_back(detail::make_ray(inside, q));
        reach.push_back((q - inside).norm());
      }
      std::vector<Hit> hits(rays.size());
      std::vector<unsigned char> blocked(segments.size());
      engine.closest_hit(rays, hits);
      engine.occluded(segments, blocked);
      for (std::size_t r = 0; r < rays.size(); ++r) {
        const bool from_outside = r % 4 < 2;
        if (detail::leaked(mesh, rays[r], hits[r], reach[r], from_outside))
          ++(from_outside ? leaks.outside : leaks.inside);
      }
      for (unsigned char b : blocked) leaks.segments += b ? 0 : 1;
      leaks.rays += static_cast<long long>(rays.size() + segments.size());
    }
    return leaks;
  };
  return tbb::parallel_reduce(tbb::blocked_range<int>(0, chunks), Leaks{}, work,
                              [](const Leaks& a, const Leaks& b) { return a + b; });
}

}  // namespace relrad::test
