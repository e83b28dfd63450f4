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

/// Per element, the part of its cosine-weighted hemisphere that does not end on a back side.
std::vector<double> open_fractions(const PatchMesh& mesh, const RayEngine& engine, int rays,
                                   std::uint64_t seed);

}  // namespace relrad
