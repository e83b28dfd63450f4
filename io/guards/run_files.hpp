// The files one command run reads and writes, known before anything is written: no output may
// be an input, be written twice, or be anything but a regular file. Files are compared by
// identity (device and inode, following symlinks), not by name, so "sub/../a", a symlink and a
// hard link to an input are all caught.
#pragma once

#include <compare>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <sys/types.h>
#include <vector>

namespace relrad {

/// An output that must not be written: it is an input, it is named twice, or it is not a
/// regular file (device, FIFO, socket, folder, symlink loop). A usage error: the CLI prints it
/// and exits with code 2 before any work.
class FileConflictError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Registers a command's inputs and outputs and refuses conflicts as soon as they appear. While
/// it lives it is the process's active run: every input file read through read_input_file
/// (io/guards/input_file.hpp), such as the meshes and CSVs a scene names, is added to it, so
/// declaring the outputs first makes a scene's mesh refused as an output before meshing starts.
/// One active run at a time (the CLI runs one command per process).
class RunFiles {
 public:
  RunFiles();
  ~RunFiles();
  RunFiles(const RunFiles&) = delete;
  RunFiles& operator=(const RunFiles&) = delete;

  /// A file the run reads; role names it in messages ("scene file"). A file that does not
  /// exist is left to its reader to report. Throws FileConflictError if it is an output.
  void input(const std::filesystem::path& file, const std::string& role);
  /// A file the run writes (role: "-o", "--fields", "frame sidecar"). Throws FileConflictError
  /// if it exists and is not a regular file, is an input, or is already an output.
  void output(const std::filesystem::path& file, const std::string& role);
  /// Before the work: removes stale temporaries of dead processes from the outputs' folders
  /// (remove_stale_temporaries) and throws OutputError if an output could not be written later
  /// (check_output_writable: missing or read-only folder).
  void prepare_outputs() const;

  /// Identity of a file: device and inode of the file, or of its folder plus its name for a
  /// file that does not exist yet.
  struct Identity {
    dev_t device = 0;
    ino_t inode = 0;
    std::string name;  ///< only for files that do not exist
    auto operator<=>(const Identity&) const = default;
  };

 private:
  struct Entry {
    std::filesystem::path file;
    std::string role;
    Identity identity;
  };
  /// Finds file among entries by identity (a fly run registers up to 500,000 outputs).
  static const Entry* find(const std::map<Identity, Entry>& entries, const Identity& id);
  std::map<Identity, Entry> m_inputs, m_outputs;
};

/// Adds file to the active RunFiles as an input, if one is alive (read_input_file calls it).
void note_run_input(const std::filesystem::path& file, const std::string& role);

/// Removes, from folder, the temporaries (".<stem>.relrad-tmp-<host>-<pid>-<n><ext>", see
/// temporary_path_for) that processes of this host which are no longer running left behind
/// (killed with SIGKILL, or by a power cut). Temporaries of live processes, and of other hosts
/// sharing the folder (a cluster's shards), are left alone. Returns how many were removed.
int remove_stale_temporaries(const std::filesystem::path& folder);

}  // namespace relrad
