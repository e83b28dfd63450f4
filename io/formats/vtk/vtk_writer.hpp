// Writing VTK XML PolyData (.vtp) files: the one writer configuration every relrad .vtp uses.
#pragma once

#include <filesystem>

class vtkPolyData;

namespace relrad {

/// Write poly to file atomically (a temporary, then rename; see atomic_file.hpp) as VTK XML
/// PolyData: appended raw binary (not base64), zlib level 1, 64-bit block headers. VTK's own
/// error messages are caught and reported in the OutputError, never printed by VTK itself.
void write_polydata(const std::filesystem::path& file, vtkPolyData* poly);

}  // namespace relrad
