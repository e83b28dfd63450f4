// Patch-to-patch form factors: Lambert's contour formula at receiver quadrature points, times a
// visibility fraction from shadow rays. Counter-based random numbers keep every estimate a pure
// function of (seed, ids), so results do not depend on the thread that computes them.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace relrad {

class PatchMesh;
class RayEngine;

/// SplitMix64 finaliser: a bijective 64-bit mix, the core of the counter-based streams.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Uniform number in [0, 1) determined by (seed, a, b, c) alone.
inline double hash_uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b,
                           std::uint64_t c) {
  const std::uint64_t h = mix64(mix64(mix64(mix64(seed) ^ a) ^ b) ^ c);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

/// A point of triangle (v0, v1, v2) from two uniforms, uniformly distributed over its area.
Eigen::Vector3d sample_triangle(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                const Eigen::Vector3d& v2, double u1, double u2);

/// A uniform point in quarter `k` (0-3) of the triangle's midpoint subdivision: four equal-area
/// strata, so four samples stratify the triangle.
Eigen::Vector3d sample_triangle_stratum(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                        const Eigen::Vector3d& v2, int k, double u1, double u2);

/// Unoccluded differential form factor from a point p (normal n, unit) to the triangle
/// (v0, v1, v2), one-sided: the triangle emits only on the side of (v1 - v0) x (v2 - v0).
/// Lambert's contour formula on the part of the triangle in front of p's tangent plane: exact,
/// finite for every p not on the triangle itself. Dimensionless.
double point_triangle_form_factor(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                                  const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                  const Eigen::Vector3d& v2);

/// Receiver quadrature level for patches i -> j: 4^level equal-area sub-triangles of i, chosen
/// from the ratio of centroid distance to patch size (3 for neighbours, 0 far away, and -1, the
/// centroid alone, farther still).
int form_factor_quadrature_level(const PatchMesh& mesh, int i, int j);

/// Unoccluded patch form factor F_ij = (1/A_i) int_{A_i} F_{dA -> j} dA: the contour formula at
/// the 3 interior points (barycentrics 2/3, 1/6, 1/6, exact for quadratics) of sub-triangles of
/// i, split at most `level` times where the source is near; levels 2 and 3 use Radon's 7 points
/// (exact for quintics) with two fewer splits. The integrand has at most a log singularity at a
/// shared edge, which no quadrature point touches. Level -1: the contour formula at i's
/// centroid. Dimensionless.
double patch_form_factor_unoccluded(const PatchMesh& mesh, int i, int j, int level);

/// F_ij with visibility: the unoccluded value times the unoccluded fraction of `rays` segments
/// between stratified random points of i and j (stream (seed, i, j)). Dimensionless.
double patch_form_factor(const PatchMesh& mesh, const RayEngine& engine, int i, int j,
                         int rays, std::uint64_t seed);

}  // namespace relrad
