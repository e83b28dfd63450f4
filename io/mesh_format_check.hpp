// Checks run on the bytes of a PLY or OFF file before OpenMesh reads it: OpenMesh 9 loops forever
// or allocates without bound on some damaged files (all found by fuzz_mesh), so what would make
// it do so is refused here with the file and line named.
#pragma once

#include <string>

#include "io/diagnostics.hpp"

namespace relrad {

/// The header of a file that starts with "ply": every line up to end_header must be a known
/// keyword with well-formed counts and PLY types. Returns false after reporting an error.
bool check_ply_header(const std::string& bytes, const std::string& display_name,
                      Diagnostics& diagnostics);

/// An OFF file (text or BINARY): keyword, counts that the file's size can hold, and every face's
/// corner count a whole number that the rest of the file can hold. Returns false after an error.
bool check_off_file(const std::string& bytes, const std::string& display_name,
                    Diagnostics& diagnostics);

}  // namespace relrad
