// Reading an input file whole, bounded: every reader of a user's file goes through here, so
// that a FIFO, a device, a folder, a symlink loop or an endless file is refused with the file's
// name instead of hanging, exhausting memory or printing a library's raw error.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "io/diagnostics.hpp"

namespace relrad {

/// Largest input files relrad reads, in bytes. JSON files (scene, observer, path) and spectrum
/// CSVs are hand-written or small tables: 64 MiB is a thousand times the largest real one. Mesh
/// files: 2 GiB holds about 40 million OBJ triangles, four times the patch cap
/// (max_patch_count). Solution files: 64 GiB, about what 10 million patches x 4096 bins take.
inline constexpr std::uint64_t max_json_file_bytes = std::uint64_t{64} << 20;
inline constexpr std::uint64_t max_csv_file_bytes = std::uint64_t{64} << 20;
inline constexpr std::uint64_t max_mesh_file_bytes = std::uint64_t{2} << 30;
inline constexpr std::uint64_t max_solution_file_bytes = std::uint64_t{64} << 30;

/// "a folder", "a FIFO (named pipe)", "a character device", "a block device", "a socket" for a
/// stat mode that is not a regular file's (also in RunFiles' messages about outputs).
std::string file_type_phrase(unsigned mode);

/// What is wrong with file as an input of at most max_bytes, in words ("is a FIFO (named pipe),
/// not a regular file", "is 3.1 GB, more than the 2 GB relrad reads for a mesh file", "does not
/// exist", "is a symlink loop"), or "" when it is a readable regular file. kind names the file
/// in the message ("mesh file"). Follows symlinks; never opens the file, so never blocks.
std::string input_file_problem(const std::filesystem::path& file, std::uint64_t max_bytes,
                               const std::string& kind);

/// input_file_problem's text for a file named inside another file (a scene's mesh or CSV),
/// to follow the name: "no such file (paths are relative to the scene file's folder)", or
/// "it is a FIFO (named pipe), not a regular file", ...
std::string named_file_problem(const std::string& problem);

/// The whole of file, or nullopt after adding an error "display_name: <problem>" to
/// diagnostics. Opens without blocking (a FIFO swapped in after the check cannot hang it),
/// checks the opened file again and reads at most max_bytes. Also registers file as an input
/// of the active run (io/guards/run_files.hpp), so that no output of the run may replace it.
std::optional<std::string> read_input_file(const std::filesystem::path& file,
                                           const std::string& display_name,
                                           std::uint64_t max_bytes, const std::string& kind,
                                           Diagnostics& diagnostics);

/// read_input_file for a file relrad reads but the run may also write (fly's own sidecars):
/// bounded and non-blocking alike, but not registered as an input.
std::optional<std::string> read_own_file(const std::filesystem::path& file,
                                         std::uint64_t max_bytes);

}  // namespace relrad
