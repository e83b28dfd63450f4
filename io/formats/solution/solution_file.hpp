// The solution file: a VTK XML PolyData (.vtp) file that ParaView opens as it is and that holds
// everything `relrad view` needs (mesh, binned radiosity, exact emission spectra, metadata).
#pragma once

#include <filesystem>
#include <span>

#include "radiosity/solution.hpp"

namespace relrad {

/// Version of the file layout written by write_solution; read_solution reads only this one.
inline constexpr int solution_format_version = 1;

/// One data array of the solution file and its unit, as listed in the file's `units` field.
struct SolutionArrayUnit {
  const char* name;      ///< array name
  const char* location;  ///< "cell", "point", "cell+point" or "field"
  const char* unit;      ///< e.g. "W m^-2 nm^-1"
};

/// The arrays of the file layout with their units (the `units` field lists them as
/// "name (location): unit").
std::span<const SolutionArrayUnit> solution_array_units();

/// Write the solution as VTK XML PolyData (.vtp), binary appended data, zlib-compressed,
/// atomically (io/guards/atomic_file.hpp). Cell data: radiosity, reflected, emission, reflectance (per
/// bin), luminance (cd m^-2), srgb, material, surface, area (m^2), normal; point data: reflected
/// (vertex reconstruction); field data: bin edges (nm), materials and their exact spectra, solver
/// report, scene file and hash, version, units. Throws OutputError if the file cannot be written
/// and std::invalid_argument if the solution's arrays do not match its mesh and grid.
void write_solution(const std::filesystem::path& file, const Solution& solution);

/// Read a file written by write_solution. Rebuilds the mesh (same face and vertex order), grid,
/// materials (spectra identical at every wavelength), arrays (bit-for-bit) and report. Throws
/// InputError naming the file and what is wrong: missing, not a VTK XML PolyData file, truncated,
/// corrupted, another format version, missing or mis-sized arrays. Never prints VTK's messages.
Solution read_solution(const std::filesystem::path& file);

}  // namespace relrad
