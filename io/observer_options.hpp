// Observer and camera options shared by `relrad view`, `probe` and `fly`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "view/camera.hpp"
#include "view/renderer.hpp"
#include "view/tonemap.hpp"

namespace relrad {

/// Raw command-line values; resolved into a CameraSpec by observer_spec().
struct ObserverArgs {
  std::filesystem::path observer_file;
  std::vector<double> position, beta, look_at, forward, up;
  double fov_deg = 40.0;
  std::string size = "640x480";
  int spp = 1;
  unsigned long long seed = 0;
};

/// --position, --beta, --look-at, --forward, --up, --fov, --size, --spp, --seed, --observer.
void add_observer_options(CLI::App& app, ObserverArgs& args, bool camera_options = true);

/// The camera: the observer file's values (if any), overridden by command-line ones. Errors in
/// the file throw InputError (file:/json/pointer); bad command-line values throw
/// CLI::ValidationError (a usage error, exit code 2).
CameraSpec observer_spec(const ObserverArgs& args);

/// Shading options shared by view and fly: --mode, --truncate, --sky, --sky-temperature,
/// --wavelengths.
struct ShadingArgs {
  std::string mode = "full";
  bool truncate = false;
  std::string sky = "black";
  double sky_value = 0.0;
  std::vector<double> wavelengths;
};
void add_shading_options(CLI::App& app, ShadingArgs& args);
ShadingOptions shading_options(const ShadingArgs& args);

/// PNG display options: --quantity, --tone, --exposure (absent: automatic from beta = 0).
struct DisplayArgs {
  std::string quantity = "colour";
  std::string tone = "clamp";
  std::optional<double> exposure;
};
void add_display_options(CLI::App& app, DisplayArgs& args);

/// Image metadata describing the observer and shading, for EXR/PNG headers.
std::vector<std::pair<std::string, std::string>> observer_metadata(const CameraSpec& spec,
                                                                   const ShadingOptions& shading);

}  // namespace relrad
