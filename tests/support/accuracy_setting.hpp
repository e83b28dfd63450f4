// One setting of the accuracy benchmark: meshing and solver options from a string such as
// "patch_count=3000,epsilon=0.005,shadow_rays=4,threads=2".
#pragma once

#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "mesh/patch_mesh.hpp"
#include "radiosity/solver.hpp"

namespace relrad {

struct AccuracySetting {
  std::string text;  // as given
  /// Replaces the scene file's meshing when set (io: load_scene with MeshingOptions).
  std::optional<MeshingOptions> meshing;
  SolverOptions solver;
  /// Start from the scene file's "solver" section (key scene_solver=1), as relrad solve
  /// does: the setting's own keys override it.
  bool scene_solver = false;
  /// The keys the setting gives, as written.
  std::set<std::string> given;

  /// The solver options for a scene whose file asks for `file` (with_scene_settings): the
  /// setting's options, with the file's values where scene_solver is set and the setting does
  /// not give the same option.
  SolverOptions solver_for(const SceneSolverSettings& file) const;
};

/// Parse "key=value,key=value,..." (an empty string: the scene's meshing, default solver).
/// Keys: setting_keys_help(). Throws std::invalid_argument naming the key or value at fault.
AccuracySetting parse_setting(const std::string& text);

/// One line per key: its name, what it sets, and the default.
std::string setting_keys_help();

}  // namespace relrad
