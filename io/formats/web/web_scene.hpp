// The scene file of the browser viewer: everything the viewer's shaders need of a solution, as
// one binary container (a JSON header describing little-endian arrays that follow it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "radiosity/solution.hpp"
#include "view/camera.hpp"

namespace relrad {

/// Version of the container layout below; the viewer refuses any other.
inline constexpr int web_scene_format_version = 1;

/// Options of the export. pose: the viewer's initial observer (position m, beta, forward and up
/// in S', vertical fov deg); emission_tolerance: largest relative error allowed for the linear
/// interpolation in ln D of the emitters' colour tables (see build_emission_table).
struct WebSceneOptions {
  CameraSpec pose;
  double emission_tolerance = 1e-5;
  std::string solution_name;
};

/// An emitter's colour over D: G(D) = integral of E(l' / D) (xbar, ybar, zbar)(l') dl' over
/// 360-830 nm (shifted_cmf_integral, in E-units x nm) at nodes ln D = log_d_min + i log_step,
/// read by linear interpolation in ln D. The step is halved from 1/256 until the largest
/// midpoint error relative to the colour's size (max_c |G_c - exact_c| / max_c |exact_c|) is
/// <= tolerance, or the step reaches 1/16384; max_error reports what was reached.
struct EmissionTable {
  double log_d_min = 0.0, log_step = 1.0;
  std::vector<float> values;  // nodes x 3
  double max_error = 0.0;
};
EmissionTable build_emission_table(const Spectrum& emission, double d_min, double d_max,
                                   double tolerance);

/// The container: bytes "RELRADW1", uint32 header length n, n bytes of JSON (space padded to a
/// multiple of 4), then the arrays, each 4-byte aligned at header["arrays"][name]["offset"]
/// from the end of the header. Arrays: positions (vertices x 3 float32, scene frame, m),
/// triangles (faces x 3 uint32), face_material, face_region (faces uint32; regions are the
/// planar pieces of a surface, for silhouette masks in tests), vertex_radiance (vertices x bins
/// float32, reflected radiance B / pi, W m^-2 sr^-1 nm^-1), cie_cumulative and cie_bar (471 x 3
/// float32 at 360, 361, ... 830 nm: the CMFs and their running integral, nm), cie_remaining
/// (the integral from there to 830 nm, formed in double: float32 differences of the running
/// integral near its total would lose the far-red tail), emission
/// (concatenated EmissionTable values). The header also holds the bin edges (nm), the
/// materials, max_beta, the Doppler range the tables serve, the pose and units.
std::vector<std::uint8_t> web_scene_container(const Solution& solution,
                                              const WebSceneOptions& options);

/// The header alone (for tests and the export summary): parsed from a container.
nlohmann::json web_scene_header(const std::vector<std::uint8_t>& container);

}  // namespace relrad
