// Checks run on the bytes of a PLY or OFF file before OpenMesh reads it: OpenMesh 9 loops forever
// or allocates without bound on some damaged files (all found by fuzz_mesh), so what would make
// it do so is refused here with the file and line named.
#pragma once

#include <string>

#include "io/diagnostics.hpp"

namespace relrad {

/// A file that OpenMesh takes as PLY (first line "ply"): every header line a known keyword with
/// well-formed counts and PLY types, then the file read the way OpenMesh 9 reads it: element
/// counts the data can hold, no list but the face's vertex_indices, in binary files only types
/// OpenMesh converts, every value read whole, every corner count within the file. Returns false
/// after reporting an error (file, line or byte).
bool check_ply_file(const std::string& bytes, const std::string& display_name,
                    Diagnostics& diagnostics);

/// An OFF file (text or BINARY): keyword, counts that the file's size can hold, and every face's
/// corner count a whole number that the rest of the file can hold. Returns false after an error.
bool check_off_file(const std::string& bytes, const std::string& display_name,
                    Diagnostics& diagnostics);

}  // namespace relrad
