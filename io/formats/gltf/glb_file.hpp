// `relrad export SOLUTION -o scene.glb`: the lit mesh as glTF 2.0 binary for other tools.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "radiosity/solution.hpp"

namespace relrad {

/// Options of the glb export. exposure: display value per cd m^-2 applied before COLOR_0 is
/// clamped to [0, 1]; 0 = automatic (0.18 over the area-weighted log-average luminance of the
/// faces, as tonemap's auto_exposure does for images).
struct GlbOptions {
  double exposure = 0.0;
  std::string solution_name;
};

/// The glTF 2.0 binary (a JSON chunk and one BIN chunk): one mesh, one triangle primitive with
/// POSITION (m, scene frame), NORMAL (area-weighted vertex normals), COLOR_0 (VEC3 float, the
/// rest-frame colour: linear sRGB of the vertex's reflected plus emitted radiance at D = 1,
/// brought into gamut, times exposure, clamped to [0, 1]), and _RADIOSITY_0 ... _RADIOSITY_k
/// (VEC4 float; bins 4k..4k+3 of the reflected radiosity at the vertex, W m^-2 nm^-1, unused
/// lanes of the last one 0), an unlit material (KHR_materials_unlit) and the bin edges, units,
/// exposure and materials in asset.extras.relrad.
std::vector<std::uint8_t> glb_bytes(const Solution& solution, const GlbOptions& options);

/// glb_bytes written atomically (io/guards/atomic_file.hpp).
void write_glb(const std::filesystem::path& file, const Solution& solution, const GlbOptions& options);

}  // namespace relrad
