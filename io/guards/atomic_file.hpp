// Output files appear whole or not at all: write a temporary beside the destination, then rename.
#pragma once

#include <filesystem>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>

namespace relrad {

/// An output file could not be written (missing or read-only folder, disk full, writer failed,
/// output would overwrite an input). The message names the file and the cause.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes file atomically. write(temporary) must create the whole output at the path it is given
/// (a new name in file's folder, with file's extension so format-by-extension writers work) and
/// throw on failure. On success the temporary is flushed to disk and renamed over file, so an
/// existing file is replaced only by a complete one; on any failure the temporary is removed, the
/// existing file is left untouched and OutputError (or write's exception) propagates.
void write_file_atomically(const std::filesystem::path& file,
                           const std::function<void(const std::filesystem::path&)>& write);

/// Throws OutputError now, before long work, when file could not be written later: its folder is
/// missing or not a folder, file is a folder, or the folder takes no new file (tried with a
/// temporary that is removed at once). Leaves nothing behind.
void check_output_writable(const std::filesystem::path& file);

/// The temporary name write_file_atomically uses for file: ".<stem>.relrad-tmp-<pid>-<n><ext>"
/// in file's folder; n counts calls in this process, so concurrent writes do not collide.
std::filesystem::path temporary_path_for(const std::filesystem::path& file);

/// Throws OutputError when out names the same file as one of inputs (same path after resolving
/// ".", "..", symlinks, or the same inode), so a command never overwrites what it reads.
void check_output_path(const std::filesystem::path& out,
                       std::span<const std::filesystem::path> inputs);

}  // namespace relrad
