// Observer and camera options shared by `relrad view`, `probe` and `fly`.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "view/apparent_mesh.hpp"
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
  int spp = default_samples_per_pixel;
  std::string seed = "0";  ///< text: checked by parse_seed, as the observer file's "seed"
  int threads = 0;  ///< TBB worker threads, 0 = all cores
  /// --fov, --size, --spp, --seed as registered by add_observer_options (null if not): with an
  /// observer file, only those given on the command line override it, even at their defaults.
  std::array<CLI::Option*, 4> camera_options{};
};

/// A 3-vector option's values (x,y,z), or CLI::ValidationError naming option (a usage error):
/// not three numbers, or not finite.
Eigen::Vector3d vector_option(const std::vector<double>& values, const std::string& option);

/// A point option (m): vector_option, and inside the geometric range (mesh/geometric_range.hpp).
Eigen::Vector3d point_option(const std::vector<double>& values, const std::string& option);

/// --position, --beta, --look-at, --forward, --up, --fov, --size, --spp, --seed, --observer,
/// --threads.
void add_observer_options(CLI::App& app, ObserverArgs& args, bool camera_options = true);

/// The camera: the observer file's values (if any), overridden by command-line ones. Errors in
/// the file throw InputError (file:/json/pointer); bad command-line values throw
/// CLI::ValidationError (a usage error, exit code 2). Also applies --threads to the whole process
/// (a tbb::global_control kept until exit; results do not depend on it) and refuses, with
/// ResourceError, an image too large for the available memory (io/guards/resource_guard.hpp).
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

/// Refuses (ResourceError) a render whose image buffers, with one float per pixel for each
/// spectral channel (--wavelengths), do not fit the memory left (io/guards/resource_guard).
/// Called once the solution is read, so the process's baseline includes it. images: how many
/// are rendered at once (fly renders one frame per thread).
void check_render_memory(const CameraSpec& spec, const ShadingOptions& shading, int images = 1);

/// PNG display options: --quantity, --tone, --exposure (absent: automatic, by default from the
/// same view at beta = 0; `view --auto-exposure self` takes it from the image itself).
struct DisplayArgs {
  std::string quantity = "colour";
  std::string tone = "clamp";
  std::optional<double> exposure;
  std::string auto_exposure = "rest";
};
void add_display_options(CLI::App& app, DisplayArgs& args, bool self_exposure = false);

/// --apparent-angle (view, fly): the apparent mesh's subdivision threshold, degrees.
void add_apparent_angle_option(CLI::App& app, ApparentMeshOptions& options);

/// The automatic exposure of spec's view seen at rest (beta = 0): the key of a copy of at most
/// 320 pixels a side and 1 sample per pixel (the log-average barely depends on resolution).
double rest_exposure(const SceneView& view, const CameraSpec& spec, const ShadingOptions& shading,
                     Quantity quantity);

/// The tone of the .vtp files' display colours: tone itself for colour pictures; for
/// --quantity total (whose exposure is per W m^-2 sr^-1, not per cd m^-2) the same curve at the
/// colour exposure of spec's view at rest (rest_exposure).
ToneSettings colour_tone(const ToneSettings& tone, const SceneView& view, const CameraSpec& spec,
                         const ShadingOptions& shading);

/// Image metadata describing the observer and shading, for EXR/PNG headers.
std::vector<std::pair<std::string, std::string>> observer_metadata(const CameraSpec& spec,
                                                                   const ShadingOptions& shading);

}  // namespace relrad
