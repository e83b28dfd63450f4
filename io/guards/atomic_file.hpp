// Output files appear whole or not at all: write a temporary beside the destination, then rename.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace relrad {

/// An output file could not be written (missing or read-only folder, disk full, writer failed,
/// output would overwrite an input). The message names the file and the cause.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// 'file', for messages.
std::string quoted_path(const std::filesystem::path& file);

/// The folder file is (or will be) in; "." for a bare file name.
std::filesystem::path folder_of(const std::filesystem::path& file);

/// Writes file atomically. write(temporary) must create the whole output at the path it is given
/// (a new name in file's folder, with file's extension so format-by-extension writers work) and
/// throw on failure. On success the temporary is flushed to disk and renamed over file, so an
/// existing file is replaced only by a complete one; on any failure the temporary is removed, the
/// existing file is left untouched and OutputError (or write's exception) propagates. A failure
/// on a full disk is reported as "No space left on device" with the file's name, whatever the
/// writer said.
void write_file_atomically(const std::filesystem::path& file,
                           const std::function<void(const std::filesystem::path&)>& write);

/// Throws OutputError now, before long work, when file could not be written later: its folder is
/// missing or not a folder, file is a folder, or the folder takes no new file (tried with a
/// temporary that is removed at once). Leaves nothing behind.
void check_output_writable(const std::filesystem::path& file);

/// The temporary name write_file_atomically uses for file:
/// ".<stem>.relrad-tmp-<host>-<pid>-<n><ext>" in file's folder; n counts calls in this
/// process, so concurrent writes do not collide, and host and pid tell a later run whether the
/// process that made it is gone (remove_stale_temporaries, io/guards/run_files.hpp).
std::filesystem::path temporary_path_for(const std::filesystem::path& file);

/// This host's name as temporary_path_for writes it (characters other than letters, digits,
/// '.' and '_' become '_'; at most 64 of them).
std::string temporary_host_name();

/// Several outputs that appear together or not at all (a command with several outputs writes
/// all of them or none). While a batch lives, write_file_atomically called on the same thread
/// writes and flushes its temporary but leaves the rename to commit(); a batch destroyed
/// without commit() (an exception, a failed writer) removes every temporary, so no output of
/// the batch appears. Batches nest per thread (the innermost takes the writes), which keeps a
/// frame's files together even when a thread waiting inside one frame runs another frame's task.
/// The renames of commit() cannot fail for want of space or permission (each temporary already
/// exists in its destination's folder).
class OutputBatch {
 public:
  OutputBatch();
  ~OutputBatch();
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;

  /// Renames every finished temporary onto its file; throws OutputError if one fails.
  void commit();

  struct Pending;

 private:
  std::vector<std::unique_ptr<Pending>> m_pending;
  OutputBatch* m_outer = nullptr;
  friend void write_file_atomically(const std::filesystem::path&,
                                    const std::function<void(const std::filesystem::path&)>&);
};

}  // namespace relrad
