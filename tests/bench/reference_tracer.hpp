// An independent Monte Carlo path-tracing reference for the radiosity solver (make_reference).
// It shares nothing with the solver beyond the loaded Scene (mesh, materials, wavelength grid):
// raw Embree 3 for rays, TBB for threads, its own counter-based random numbers.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "radiosity/scene.hpp"

namespace relrad::reference {

/// A uniform number in [0, 1) that depends only on (seed, point, sample, dimension), so every
/// estimate is the same for any thread count and order of work.
double uniform(std::uint64_t seed, std::uint64_t point, std::uint64_t sample, std::uint64_t dim);

/// Material spectra averaged over each bin exactly as the solver bins them (materials x bins):
/// reflectance clamped to [0, 1], emitted radiance in W m^-2 sr^-1 nm^-1.
struct BinnedMaterials {
  Eigen::ArrayXXd rho, radiance;
  Eigen::ArrayXd width_nm;
  /// Bin-summed exitance pi sum_b width_b L_b of material m, W m^-2.
  double exitance(int material) const;
};
BinnedMaterials bin_materials(const Scene& scene);

/// A point on the front side of a face, with its share of its surface's area, its distance to
/// its surface's boundary (edge_m) and to the nearest other surface (clear_m: where another
/// surface stands on this one, hangs over it or meets it at a corner), m; inf when none.
struct SamplePoint {
  int face = 0, surface = 0;
  Eigen::Vector3d x, n;
  double weight_m2 = 0, edge_m = 0, clear_m = 0;
};

/// Stratified, area-weighted points on every non-emitting surface (or on every surface with
/// include_emitters): per surface at least 16 and about min_points x its share of the area, at
/// least min_points in all; each triangle is split into k^2 equal sub-triangles, one jittered
/// point in each (shrunk towards the sub-triangle's centroid, so never on an edge).
std::vector<SamplePoint> sample_points(const Scene& scene, const BinnedMaterials& binned,
                                       int min_points, std::uint64_t seed, bool include_emitters);

struct TraceOptions {
  /// Paths per point; rounded up to a multiple of batches.
  int paths = 65536;
  std::uint64_t seed = 1;
  /// Bounces after the first hit; 0 gives direct light only (next-event estimation at the point).
  int max_bounces = 100000;
  /// Independent batches for the standard error (each stratified on its own).
  int batches = 16;
};

/// Per point: irradiance per bin (W m^-2 nm^-1), and R = sum_b width_b rho_b H_b (W m^-2) with
/// its standard error from the spread of the batch means.
struct PointEstimate {
  Eigen::ArrayXd irradiance;
  double reflected_w_m2 = 0, standard_error = 0;
  /// ReferenceTracer::lit_fraction of the point, when its caller asks for it (make_reference).
  double lit = 0;
};

/// The scene's triangles in an Embree scene; estimates irradiance by path tracing with
/// next-event estimation on emitter triangles. One-sided Lambertian surfaces.
class ReferenceTracer {
 public:
  explicit ReferenceTracer(const Scene& scene);
  ~ReferenceTracer();
  ReferenceTracer(const ReferenceTracer&) = delete;
  ReferenceTracer& operator=(const ReferenceTracer&) = delete;

  PointEstimate estimate(const SamplePoint& p, std::uint64_t point_index,
                         const TraceOptions& options) const;
  /// The unoccluded share of p's direct irradiance (bin sums), from per_side^2 area samples
  /// (stratum centres, no randomness) on each emitter face, weighted by L cos cos' / d^2 dA:
  /// 1 when every sample is seen (fully lit), 0 when none is or no emitter front faces p.
  double lit_fraction(const SamplePoint& p, int per_side = 16) const;
  const BinnedMaterials& binned() const { return m_binned; }
  /// Distance (m) rays start off their surface along its normal, and stop short of a light.
  double epsilon_m() const { return m_epsilon; }

 private:
  struct Embree;
  struct PathState;
  std::vector<double> emitter_choice(const Eigen::Vector3d& origin, const Eigen::Vector3d& n) const;
  void add_direct(PathState& s, const Eigen::Vector3d& origin, const Eigen::Vector3d& n,
                  double u0, double u1, const std::vector<double>& choice) const;
  void trace_path(PathState& s, const SamplePoint& p, double u0, double u1, double v0, double v1,
                  std::uint64_t point, std::uint64_t sample, const TraceOptions& options,
                  const std::vector<double>& point_choice) const;

  const Scene& m_scene;
  BinnedMaterials m_binned;
  std::unique_ptr<Embree> m_embree;
  std::vector<int> m_emitters;          // emitter faces
  std::vector<double> m_emitter_cdf;    // by area x bin-summed exitance, ends at 1
  std::vector<double> m_emitter_radiance;  // per emitter face: bin-summed radiance, W m^-2 sr^-1
  std::vector<double> m_power_choice;      // the choice by power (next events at bounces), ends at 1
  double m_emitted_w = 0;               // sum of area x exitance, W
  double m_epsilon = 1e-6;
};

}  // namespace relrad::reference
