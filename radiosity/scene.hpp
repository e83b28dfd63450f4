// A stationary scene as the solver sees it: materials, the patch mesh and the wavelength grid.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mesh/patch_mesh.hpp"
#include "radiosity/spectrum.hpp"
#include "radiosity/wavelength_grid.hpp"

namespace relrad {

/// A diffuse material: reflectance (dimensionless, in [0, 1]) and an optional emission, the
/// emitted spectral radiance in W m^-2 sr^-1 nm^-1 (exitance is pi times it).
struct Material {
  std::string name;
  Spectrum reflectance = Spectrum::uniform(0.0);
  std::optional<Spectrum> emission;
};

/// The accuracy a scene file asks of the solve ("solver" in the scene JSON): unset ones keep
/// SolverOptions' defaults, and `relrad solve`'s options override them (apply in solver.hpp).
struct SceneSolverSettings {
  std::optional<double> link_threshold;  // SolverOptions::refine_epsilon, dimensionless
  std::optional<double> emitter_link_threshold;  // SolverOptions::emitter_epsilon, dimensionless
  std::optional<int> refine_rounds;
  std::optional<double> refine_jump;     // SolverOptions::element_epsilon, dimensionless
  std::optional<int> split_levels;
  std::optional<double> min_element_m;   // m
  std::optional<int> max_elements;
  std::optional<bool> area_weighted_links;  // SolverOptions::area_weighted_links
};

/// Every surface and light at rest in the scene frame. Lengths in m.
struct Scene {
  std::vector<Material> materials;
  PatchMesh mesh;
  WavelengthGrid grid;
  /// The fastest observer the grid was built for.
  double max_beta = 0.9;
  MeshingReport meshing;
  SceneSolverSettings solver;
  /// Non-fatal findings (extrapolated spectra, no emitter, ...), one line each.
  std::vector<std::string> warnings;
  /// Where the scene came from, for output metadata.
  std::string source_file;
  std::string source_hash;
};

}  // namespace relrad
