// Reading triangle meshes from OBJ, PLY, OFF and STL files (through OpenMesh), with OBJ objects
// and groups kept apart so that each can get its own material.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/diagnostics.hpp"
#include "mesh/tri_mesh.hpp"

namespace relrad {

/// One named part of a mesh file: an OBJ object or group ("o"/"g" name; faces before any name
/// are in "default"), or the whole file (name "") for the other formats. Lengths as in the file.
struct MeshPart {
  std::string name;
  TriMesh mesh;
};

/// File extensions read_mesh_file understands, lower case with the dot.
const std::vector<std::string>& supported_mesh_extensions();

/// Read path (format from its extension, case-insensitive). Polygons are triangulated, isolated
/// vertices dropped. Errors (unreadable, unsupported, binary data in a text format, no faces,
/// non-finite coordinates) and warnings (faces OpenMesh could not add) go to diagnostics under
/// display_name. Returns the parts with at least one face; empty after an error.
std::vector<MeshPart> read_mesh_file(const std::filesystem::path& path,
                                     const std::string& display_name, Diagnostics& diagnostics);

}  // namespace relrad
