#include "io/guards/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "io/guards/signals.hpp"

namespace relrad {

namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

/// The folder file will live in; "." for a bare file name.
fs::path folder_of(const fs::path& file) {
  fs::path folder = file.parent_path();
  return folder.empty() ? fs::path(".") : folder;
}

/// Refuse early, with the cause in words, what rename or the writer would only fail on later.
void check_folder(const fs::path& file) {
  const fs::path folder = folder_of(file);
  std::error_code ec;
  const fs::file_status status = fs::status(folder, ec);
  if (!fs::exists(status))
    throw OutputError("cannot write " + quoted(file) + ": folder " + quoted(folder) +
                      " does not exist");
  if (!fs::is_directory(status))
    throw OutputError("cannot write " + quoted(file) + ": " + quoted(folder) +
                      " is not a folder");
  if (fs::is_directory(fs::status(file, ec)))
    throw OutputError("cannot write " + quoted(file) + ": it is a folder");
}

/// Create the temporary exclusively (so its name is ours) to learn early whether the folder takes
/// new files; errno says why not.
void reserve(const fs::path& file, const fs::path& temporary) {
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    throw OutputError("cannot write " + quoted(file) + ": cannot create a file in " +
                      quoted(folder_of(file)) + ": " + std::strerror(errno));
  ::close(fd);
}

/// Flush the temporary's data to disk before the rename makes it visible, so a crash right after
/// the rename cannot leave an empty or partial file under the final name.
void flush_to_disk(const fs::path& file, const fs::path& temporary) {
  const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw OutputError("cannot write " + quoted(file) + ": the writer left no file (" +
                      std::strerror(errno) + ")");
  const int result = ::fsync(fd);
  const int saved_errno = errno;
  ::close(fd);
  // EINVAL: the file system does not support fsync (e.g. some virtual file systems); harmless.
  if (result != 0 && saved_errno != EINVAL)
    throw OutputError("cannot write " + quoted(file) + ": flushing to disk failed: " +
                      std::strerror(saved_errno));
}

}  // namespace

fs::path temporary_path_for(const fs::path& file) {
  static std::atomic<unsigned> counter{0};
  // Appended piece by piece: g++ 12 warns falsely (-Wrestrict) on "." + std::string.
  std::string name(1, '.');
  name += file.stem().string();
  name += ".relrad-tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  name += file.extension().string();
  return folder_of(file) / name;
}

void write_file_atomically(const fs::path& file,
                           const std::function<void(const fs::path&)>& write) {
  check_folder(file);
  const fs::path temporary = temporary_path_for(file);
  const TemporaryFileGuard on_signal(temporary);  // SIGINT/SIGTERM remove it too
  reserve(file, temporary);
  try {
    write(temporary);
    flush_to_disk(file, temporary);
    std::error_code ec;
    fs::rename(temporary, file, ec);
    if (ec)
      throw OutputError("cannot write " + quoted(file) + ": renaming the finished temporary " +
                        quoted(temporary) + " failed: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

void check_output_writable(const fs::path& file) {
  check_folder(file);
  const fs::path temporary = temporary_path_for(file);
  const TemporaryFileGuard on_signal(temporary);
  reserve(file, temporary);
  std::error_code ignored;
  fs::remove(temporary, ignored);
}

void check_output_path(const fs::path& out, std::span<const fs::path> inputs) {
  std::error_code ec;
  const fs::path out_resolved = fs::weakly_canonical(fs::absolute(out, ec), ec);
  for (const fs::path& input : inputs) {
    std::error_code ec_in;
    const fs::path in_resolved = fs::weakly_canonical(fs::absolute(input, ec_in), ec_in);
    // Same inode covers hard links and bind mounts that path resolution cannot see.
    const bool same = (!ec && !ec_in && out_resolved == in_resolved) ||
                      (fs::exists(out, ec_in) && fs::equivalent(out, input, ec_in));
    if (same)
      throw OutputError("output " + quoted(out) + " is the input " + quoted(input) +
                        "; writing it would destroy the input: choose another output path");
  }
}

}  // namespace relrad
