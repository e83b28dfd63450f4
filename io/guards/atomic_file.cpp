#include "io/guards/atomic_file.hpp"

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "io/guards/signals.hpp"

namespace relrad {

namespace fs = std::filesystem;

/// 'p', built piece by piece: g++ 12 warns falsely (-Wrestrict) on "'" + std::string.
std::string quoted_path(const fs::path& p) {
  std::string text(1, '\'');
  text += p.string();
  text += '\'';
  return text;
}

/// The folder file will live in; "." for a bare file name.
fs::path folder_of(const fs::path& file) {
  fs::path folder = file.parent_path();
  return folder.empty() ? fs::path(".") : folder;
}

namespace {

/// Refuse early, with the cause in words, what rename or the writer would only fail on later.
void check_folder(const fs::path& file) {
  const fs::path folder = folder_of(file);
  std::error_code ec;
  const fs::file_status status = fs::status(folder, ec);
  if (!fs::exists(status))
    throw OutputError("cannot write " + quoted_path(file) + ": folder " + quoted_path(folder) +
                      " does not exist");
  if (!fs::is_directory(status))
    throw OutputError("cannot write " + quoted_path(file) + ": " + quoted_path(folder) +
                      " is not a folder");
  if (fs::is_directory(fs::status(file, ec)))
    throw OutputError("cannot write " + quoted_path(file) + ": it is a folder");
}

/// Create the temporary exclusively (so its name is ours) to learn early whether the folder takes
/// new files; errno says why not.
void reserve(const fs::path& file, const fs::path& temporary) {
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    throw OutputError("cannot write " + quoted_path(file) + ": cannot create a file in " +
                      quoted_path(folder_of(file)) + ": " + std::strerror(errno));
  ::close(fd);
}

/// Flush the temporary's data to disk before the rename makes it visible, so a crash right after
/// the rename cannot leave an empty or partial file under the final name.
void flush_to_disk(const fs::path& file, const fs::path& temporary) {
  const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw OutputError("cannot write " + quoted_path(file) + ": the writer left no file (" +
                      std::strerror(errno) + ")");
  const int result = ::fsync(fd);
  const int saved_errno = errno;
  ::close(fd);
  // EINVAL: the file system does not support fsync (e.g. some virtual file systems); harmless.
  if (result != 0 && saved_errno != EINVAL)
    throw OutputError("cannot write " + quoted_path(file) + ": flushing to disk failed: " +
                      std::strerror(saved_errno));
}

/// Temporaries of write_file_atomically calls on this thread go to the innermost live batch.
thread_local OutputBatch* t_batch = nullptr;

}  // namespace

struct OutputBatch::Pending {
  fs::path file, temporary;
  TemporaryFileGuard on_signal;  // SIGINT/SIGTERM/SIGHUP remove the temporary until the rename
  Pending(fs::path f, fs::path t) : file(std::move(f)), temporary(std::move(t)), on_signal(temporary) {}
};

namespace {

/// On a full disk writers say many things (VTK dumps its pipeline state); say what it is. The
/// temporary is still there, so the free space is what the failed write left: less than one
/// write buffer (VTK's and OpenImageIO's are below 1 MiB).
std::string no_space_message(const fs::path& file) {
  struct statvfs st {};
  if (::statvfs(folder_of(file).c_str(), &st) != 0) return "";
  const double free_bytes = static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
  if (free_bytes >= 1024.0 * 1024.0) return "";
  return "cannot write " + quoted_path(file) + ": No space left on device (" +
         std::to_string(static_cast<long long>(free_bytes / 1024.0)) + " kB free in " +
         quoted_path(folder_of(file)) + ")";
}

void rename_into_place(const fs::path& file, const fs::path& temporary) {
  std::error_code ec;
  fs::rename(temporary, file, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw OutputError("cannot write " + quoted_path(file) + ": renaming the finished temporary " +
                      quoted_path(temporary) + " failed: " + ec.message());
  }
}

}  // namespace

std::string temporary_host_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0 || host[0] == 0) return "localhost";
  std::string name;
  for (const char* c = host; *c && name.size() < 64; ++c)
    name += std::isalnum(static_cast<unsigned char>(*c)) || *c == '.' || *c == '_' ? *c : '_';
  return name;
}

fs::path temporary_path_for(const fs::path& file) {
  static std::atomic<unsigned> counter{0};
  static const std::string host = temporary_host_name();
  // Appended piece by piece: g++ 12 warns falsely (-Wrestrict) on "." + std::string.
  std::string name(1, '.');
  name += file.stem().string();
  name += ".relrad-tmp-" + host + "-" + std::to_string(::getpid()) + "-" +
          std::to_string(counter++);
  name += file.extension().string();
  return folder_of(file) / name;
}

void write_file_atomically(const fs::path& file,
                           const std::function<void(const fs::path&)>& write) {
  check_folder(file);
  auto pending = std::make_unique<OutputBatch::Pending>(file, temporary_path_for(file));
  const fs::path& temporary = pending->temporary;
  reserve(file, temporary);
  try {
    write(temporary);
    flush_to_disk(file, temporary);
  } catch (...) {
    const std::string full = no_space_message(file);
    std::error_code ignored;
    fs::remove(temporary, ignored);
    if (!full.empty()) throw OutputError(full);
    throw;
  }
  if (t_batch) {
    t_batch->m_pending.push_back(std::move(pending));
    return;
  }
  rename_into_place(file, temporary);
}

OutputBatch::OutputBatch() : m_outer(t_batch) { t_batch = this; }

OutputBatch::~OutputBatch() {
  t_batch = m_outer;
  for (const auto& p : m_pending) {
    std::error_code ignored;
    fs::remove(p->temporary, ignored);
  }
}

void OutputBatch::commit() {
  // Taken out first: a rename that fails leaves the remaining temporaries to the destructor.
  std::vector<std::unique_ptr<Pending>> pending = std::move(m_pending);
  m_pending.clear();
  for (std::size_t i = 0; i < pending.size(); ++i) {
    try {
      rename_into_place(pending[i]->file, pending[i]->temporary);
    } catch (...) {
      for (std::size_t j = i + 1; j < pending.size(); ++j) m_pending.push_back(std::move(pending[j]));
      throw;
    }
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

}  // namespace relrad
