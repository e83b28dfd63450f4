#include "io/guards/input_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/guards/resource_guard.hpp"
#include "io/guards/run_files.hpp"

namespace relrad {

namespace {

/// The problem with a file whose stat (or fstat) gave st; "" if none.
std::string status_problem(const struct stat& st, std::uint64_t max_bytes,
                           const std::string& kind) {
  if (!S_ISREG(st.st_mode)) return "is " + file_type_phrase(st.st_mode) + ", not a regular file";
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    std::string size = format_bytes(static_cast<double>(st.st_size));
    const std::string limit = format_bytes(static_cast<double>(max_bytes));
    if (size == limit) size = std::to_string(st.st_size) + " bytes";  // just over the limit
    return "is " + size + ", more than the " + limit + " relrad reads for a " + kind;
  }
  return "";
}

/// The problem stat's errno names, in words.
std::string errno_problem(int error) {
  if (error == ENOENT) return "does not exist";
  if (error == ELOOP) return "is a symlink loop (too many levels of symbolic links)";
  if (error == ENOTDIR) return "does not exist (a part of its path is not a folder)";
  return std::string("cannot be read: ") + std::strerror(error);
}

/// Reads fd to its end or until max_bytes + 1 bytes (so a file that grew is seen to be too
/// long); "" problem on success.
std::string read_all(int fd, std::uint64_t max_bytes, std::string& bytes) {
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return std::string("cannot be read: ") + std::strerror(errno);
    if (got == 0) return "";
    bytes.append(buffer, static_cast<std::size_t>(got));
    if (bytes.size() > max_bytes)
      return "is longer than the " + format_bytes(static_cast<double>(max_bytes)) +
             " relrad reads (it grew while being read)";
  }
}

/// The bytes of file or the problem in words.
std::string read_bounded(const std::filesystem::path& file, std::uint64_t max_bytes,
                         const std::string& kind, std::string& bytes) {
  // O_NONBLOCK: opening a FIFO without a writer would otherwise wait forever.
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return errno_problem(errno);
  struct stat st {};
  std::string problem = ::fstat(fd, &st) != 0 ? errno_problem(errno)
                                              : status_problem(st, max_bytes, kind);
  if (problem.empty()) {
    // Regular files never block; clear the flag anyway so reads behave as usual.
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    bytes.reserve(static_cast<std::size_t>(st.st_size));
    problem = read_all(fd, max_bytes, bytes);
  }
  ::close(fd);
  return problem;
}

}  // namespace

std::string file_type_phrase(unsigned mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

std::string input_file_problem(const std::filesystem::path& file, std::uint64_t max_bytes,
                               const std::string& kind) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return errno_problem(errno);
  if (std::string problem = status_problem(st, max_bytes, kind); !problem.empty()) return problem;
  if (::access(file.c_str(), R_OK) != 0) return std::string("cannot be read: ") + std::strerror(errno);
  return "";
}

std::string named_file_problem(const std::string& problem) {
  if (problem == "does not exist")
    return "no such file (paths are relative to the scene file's folder)";
  return "it " + problem;
}

std::optional<std::string> read_input_file(const std::filesystem::path& file,
                                           const std::string& display_name,
                                           std::uint64_t max_bytes, const std::string& kind,
                                           Diagnostics& diagnostics) {
  note_run_input(file, kind);
  std::string bytes;
  const std::string problem = read_bounded(file, max_bytes, kind, bytes);
  if (!problem.empty()) {
    diagnostics.error(display_name, "", "cannot open " + kind + ": it " + problem);
    return std::nullopt;
  }
  return bytes;
}

std::optional<std::string> read_own_file(const std::filesystem::path& file,
                                         std::uint64_t max_bytes) {
  std::string bytes;
  if (!read_bounded(file, max_bytes, "file", bytes).empty()) return std::nullopt;
  return bytes;
}

}  // namespace relrad
