// Cosine rays from every element: where its hemisphere escapes the scene or ends on the back of a
// one-sided surface. The solver's energy report and its open-fraction push rest on them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace relrad {

class PatchMesh;
class RayEngine;

/// Per patch, the fractions of its cosine-weighted hemisphere (stratified rays) that escape the
/// scene and that end on the back side of a one-sided surface (a lamp's back, seen from the
/// ceiling): no link carries that power, the back side absorbs it.
struct Exits {
  std::vector<double> escape, back;
};

/// Exits of every patch from at least `rays` cosine rays; patches carrying a large share of the
/// power (power: A_i B_i per patch, W) get a share of a budget of rays x patches, up to
/// max_rays, so that the escaped-power figure is not dominated by the sampling noise of a few
/// lamp patches. Deterministic: stratified rays from (seed, patch, ray).
Exits exit_fractions(const PatchMesh& mesh, const RayEngine& engine, int rays,
                     std::span<const double> power, std::uint64_t seed, int max_rays = 4096);

/// Per element, how far (m) each of its `per` stratified cosine rays travels before it ends:
/// 0 on a back side, +inf where it escapes the scene; sorted, element i's at
/// distance_m[i * per, (i + 1) * per). What the push's open fractions at every scale come from.
struct RayReach {
  int per = 0;
  std::vector<float> distance_m;
  /// The part of element i's rays that travel farther than d_m (m): the part of its
  /// cosine-weighted hemisphere that light from beyond d_m reaches.
  double open(int i, double d_m) const;
};

/// RayReach of every element from about `rays` rays (the nearest square), seeded like
/// exit_fractions: deterministic for any thread count.
RayReach ray_reach(const PatchMesh& mesh, const RayEngine& engine, int rays, std::uint64_t seed);

/// Per element, the part of its cosine-weighted hemisphere that ends neither on a back side nor
/// on anything within covered_m (m): what a cluster link's light, from a source farther
/// off than that, can reach. An element under a frame's rail 1 mm above it, or under a sheet
/// pinned to a board, is covered; one beside a wall is not (only its rays nearly along the
/// floor end that close).
std::vector<double> open_fractions(const RayReach& reach, double covered_m = 0.0);

}  // namespace relrad
