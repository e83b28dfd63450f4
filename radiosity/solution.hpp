// The scene-frame lighting solution: everything a view of any observer needs, and nothing else.
#pragma once

#include <array>

#include <string>
#include <vector>

#include <Eigen/Core>

#include "radiosity/scene.hpp"

namespace relrad {

/// How the solve went, for reports and file metadata.
struct SolverReport {
  std::string method;              // e.g. "hierarchical radiosity with clustering"
  int iterations = 0;
  /// Element subdivision rounds that split elements (SolverOptions::refine_rounds).
  int refine_rounds = 0;
  /// Final residual relative to the emitted power, and the tolerance asked for.
  double residual = 0.0;
  double tolerance = 0.0;
  int max_iterations = 0;
  /// "converged" or "iteration cap".
  std::string stop_reason;
  /// Passes whose iteration diverged with the enclosure-weighted push and ran again with the
  /// patches' own weights (SolverOptions::enclosure_scale). Not serialised.
  int plain_push_passes = 0;
  long long links = 0;             // links or matrix entries
  /// Links an element gathers over (those received at it and at every cluster holding it), of
  /// the last link build: median, 90th and 99th percentile and largest over the elements.
  std::array<long long, 4> links_per_element{};
  long long rays = 0;              // visibility rays cast
  double form_factor_seconds = 0.0;
  /// Of form_factor_seconds: the shadow-ray casting alone (rays / this = visibility rays/s).
  double visibility_seconds = 0.0;
  double solve_seconds = 0.0;
  double total_seconds = 0.0;
  double peak_memory_mb = 0.0;
  int threads = 0;
  unsigned long long seed = 0;
  /// Emitted and absorbed power summed over the bins, W, and escaped power for open scenes.
  double emitted_w = 0.0, absorbed_w = 0.0, escaped_w = 0.0;
  /// Of absorbed_w: power that ends on the back side of a one-sided surface (black there), W.
  /// Not serialised.
  double absorbed_back_w = 0.0;
};

/// Radiosity of every patch of the scene mesh on the scene wavelength grid. Only the reflected
/// part lives on the bins; emission stays the materials' exact spectra.
struct Solution {
  Scene scene;
  /// patches x bins, bin averages in W m^-2 nm^-1: reflected radiosity rho * H ...
  Eigen::MatrixXf reflected;
  /// ... and emitted exitance pi * L_e; total radiosity B = emitted + reflected.
  Eigen::MatrixXf emitted;
  /// vertices x bins: reflected radiosity reconstructed smoothly at the mesh vertices.
  Eigen::MatrixXf vertex_reflected;
  SolverReport report;
};

}  // namespace relrad
