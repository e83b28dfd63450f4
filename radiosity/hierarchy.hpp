// Link refinement for hierarchical radiosity with clustering: every receiver patch gathers from
// the cluster tree, through links whose estimated transport is below the refinement threshold.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace relrad {

class PatchMesh;
class RayEngine;
class ClusterTree;

/// Refinement settings. Radiosities are scalars summed over bins, W m^-2.
struct LinkOptions {
  /// Relative threshold: a link to a cluster is kept when its estimated irradiance contribution
  /// F_est * B_est is at most epsilon * b_reference; otherwise the cluster is split.
  double epsilon = 0.01;
  /// Mean radiosity of the scene, W m^-2 (the scale the error is relative to).
  double b_reference = 1.0;
  /// Estimated reflected radiosity added to every cluster's emission in B_est, W m^-2.
  double b_ambient = 0.0;
  /// Shadow rays per link (and point pairs per cluster link).
  int shadow_rays = 4;
  std::uint64_t seed = 1;
};

/// All links, grouped by receiver patch: links of patch i are [offsets[i], offsets[i+1]).
/// factor[k] is the area-averaged form factor from the receiver to cluster node source[k]
/// (dimensionless), visibility included; irradiance H_i = sum_k factor[k] * B(source[k]).
struct LinkSet {
  std::vector<long long> offsets;
  std::vector<int> source;
  std::vector<float> factor;
  long long rays = 0;
  long long leaf_links = 0;
  long long size() const { return static_cast<long long>(source.size()); }
};

/// Refine links for every receiver patch against the tree, starting at the root. Each receiver
/// is independent and draws its random numbers from (seed, receiver, source), so the result is
/// identical for any number of TBB threads. progress(fraction) is called from this thread.
LinkSet build_links(const PatchMesh& mesh, const ClusterTree& tree, const RayEngine& engine,
                    const LinkOptions& options, const std::function<void(double)>& progress);

}  // namespace relrad
