// Ray-casting throughput of RayEngine: 2M random rays against a ~100k-triangle closed mesh
// (an inward icosphere, level 6: 81920 triangles), single-threaded and on 2 TBB threads, for
// rtcIntersect1 (closest_hit), rtcOccluded1 (occluded) and the 16-wide packets
// (rtcIntersect16 / rtcOccluded16 through the batched forms), in the watertight mode relrad uses
// and in Embree's fast mode, so the cost of watertightness shows. Then the leaks of both modes
// on a sphere like issue 13's (radius 1 m, patch_size 0.03 m: 33,424 CGAL patches;
// tests/mesh/ray_leaks.hpp): rays at
// shared edges, and rays aimed exactly at vertices. Prints M rays/s and leak counts. Run by hand.
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "mesh/patch_mesh.hpp"
#include "mesh/primitives.hpp"
#include "mesh/ray_engine.hpp"
#include "../mesh/ray_leaks.hpp"

namespace {

using relrad::Hit;
using relrad::Ray;

std::vector<Ray> random_rays(int count) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), length(0.0f, 2.0f);
  std::normal_distribution<float> normal;
  std::vector<Ray> rays(count);
  for (Ray& ray : rays) {
    do ray.origin = Eigen::Vector3f(unit(rng), unit(rng), unit(rng));
    while (ray.origin.norm() > 0.9f);
    ray.direction = Eigen::Vector3f(normal(rng), normal(rng), normal(rng)).normalized();
    ray.t_far = length(rng);  // segments: some reach the sphere, some do not
  }
  return rays;
}

/// Run work(begin, end) over [0, count) on `threads` threads in chunks; return M rays/s.
double rays_per_second(int threads, std::size_t count,
                       const std::function<void(std::size_t, std::size_t)>& work) {
  tbb::task_arena arena(threads);
  const auto start = std::chrono::steady_clock::now();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) { work(r.begin(), r.end()); });
  });
  const std::chrono::duration<double> seconds = std::chrono::steady_clock::now() - start;
  return count / seconds.count() / 1e6;
}
void throughput(const relrad::PatchMesh& mesh, relrad::RayPrecision precision,
                const std::vector<Ray>& rays) {
  const relrad::RayEngine engine(mesh, precision);
  std::vector<Hit> hits(rays.size());
  std::vector<unsigned char> blocked(rays.size());
  const std::span<const Ray> all(rays);
  // The same rays ignoring two faces each (as patch-to-patch segments do): runs Embree's filter.
  std::vector<Ray> ignoring = rays;
  for (std::size_t i = 0; i < ignoring.size(); ++i) {
    ignoring[i].ignore0 = static_cast<int>(i % mesh.face_count());
    ignoring[i].ignore1 = static_cast<int>((7 * i) % mesh.face_count());
  }
  auto intersect1 = [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) hits[i] = engine.closest_hit(rays[i]);
  };
  auto occluded1 = [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) blocked[i] = engine.occluded(rays[i]);
  };
  auto intersect16 = [&](std::size_t b, std::size_t e) {
    engine.closest_hit(all.subspan(b, e - b), std::span<Hit>(hits).subspan(b, e - b));
  };
  auto occluded16 = [&](std::size_t b, std::size_t e) {
    engine.occluded(all.subspan(b, e - b), std::span<unsigned char>(blocked).subspan(b, e - b));
  };
  auto occluded16_ignore = [&](std::size_t b, std::size_t e) {
    engine.occluded(std::span<const Ray>(ignoring).subspan(b, e - b),
                    std::span<unsigned char>(blocked).subspan(b, e - b));
  };
  const std::pair<const char*, std::function<void(std::size_t, std::size_t)>> modes[] = {
      {"rtcIntersect1 ", intersect1},
      {"rtcOccluded1  ", occluded1},
      {"rtcIntersect16", intersect16},
      {"rtcOccluded16 ", occluded16},
      {"rtcOccluded16 + ignore filter", occluded16_ignore}};
  std::printf("%s mode:\n", precision == relrad::RayPrecision::Watertight ? "watertight" : "fast");
  for (const auto& [name, work] : modes) {
    const double one = rays_per_second(1, rays.size(), work);
    const double two = rays_per_second(2, rays.size(), work);
    std::printf("  %s  1 thread: %6.2f M rays/s   2 threads: %6.2f M rays/s\n", name, one, two);
  }
  occluded16(0, rays.size());
  intersect16(0, rays.size());
  std::size_t escaped = 0, occluded = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) escaped += hits[i].face < 0, occluded += blocked[i];
  std::printf("  check: %zu of the segments end before the sphere, %zu reach it\n", escaped,
              occluded);
}

/// surface remeshed by CGAL to edges of edge_m (0: its triangles as they are).
relrad::PatchMesh mesh_of(relrad::TriMesh surface, double edge_m) {
  std::vector<relrad::Surface> surfaces;
  surfaces.push_back({"sphere", std::move(surface), 0, edge_m});
  relrad::MeshingReport report;
  return relrad::build_patch_mesh(surfaces, report);
}

}  // namespace

int main() {
  const relrad::PatchMesh mesh = mesh_of(relrad::make_sphere({0, 0, 0}, 1.0, 0.018, true), 0.0);
  const std::vector<Ray> rays = random_rays(2'000'000);
  std::printf("mesh: %d triangles; %zu rays\n", mesh.face_count(), rays.size());
  for (const auto precision : {relrad::RayPrecision::Watertight, relrad::RayPrecision::Fast})
    throughput(mesh, precision, rays);

  const relrad::PatchMesh sphere = mesh_of(relrad::make_sphere({0, 0, 0}, 1.0, 0.03, false), 0.03);
  std::printf("leaks on a %d-patch sphere (6 rays per sample, half aimed at edge points):\n",
              sphere.face_count());
  for (const auto precision : {relrad::RayPrecision::Watertight, relrad::RayPrecision::Fast}) {
    const relrad::RayEngine engine(sphere, precision);
    for (const double vertex_share : {0.0, 1.0}) {
      const relrad::test::Leaks leaks =
          relrad::test::count_leaks(sphere, engine, 4.0, 0.9, 500'000, vertex_share, 1);
      std::printf("  %-10s aimed at %s: %s\n",
                  precision == relrad::RayPrecision::Watertight ? "watertight" : "fast",
                  vertex_share > 0 ? "vertices" : "edges   ", leaks.summary().c_str());
    }
  }
  return 0;
}
