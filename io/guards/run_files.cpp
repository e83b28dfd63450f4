#include "io/guards/run_files.hpp"

#include <cctype>
#include <cerrno>
#include <csignal>
#include <mutex>
#include <set>
#include <string_view>

#include <sys/stat.h>
#include <unistd.h>

#include "io/guards/atomic_file.hpp"
#include "io/guards/input_file.hpp"

namespace relrad {

namespace fs = std::filesystem;

namespace {

std::mutex g_active_mutex;
RunFiles* g_active = nullptr;

/// The identity of file, and whether it exists. A missing file is its folder's identity plus
/// its name; a missing folder, the absolute path itself (no other file can match it).
RunFiles::Identity identify(const fs::path& file, struct stat& st, bool& exists) {
  RunFiles::Identity id;
  exists = ::stat(file.c_str(), &st) == 0;
  if (exists) {
    id.device = st.st_dev;
    id.inode = st.st_ino;
    return id;
  }
  struct stat folder {};
  id.name = file.filename().string();
  if (::stat(folder_of(file).c_str(), &folder) == 0) {
    id.device = folder.st_dev;
    id.inode = folder.st_ino;
  } else {
    std::error_code ec;
    id.name = fs::absolute(file, ec).lexically_normal().string();
  }
  return id;
}

/// Whether the digits in text name a process of this host that no longer runs.
bool dead_process(std::string_view digits) {
  if (digits.empty() || digits.size() > 9) return false;
  for (char c : digits)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  const pid_t pid = static_cast<pid_t>(std::stol(std::string(digits)));
  if (pid <= 0 || pid == ::getpid()) return false;
  return ::kill(pid, 0) != 0 && errno == ESRCH;
}

/// For a temporary's name, the part after ".relrad-tmp-": "<host>-<pid>-<n><ext>" (or, from
/// relrad before hosts were recorded, "<pid>-<n><ext>"). True if it was made on this host by a
/// process that is gone.
bool stale_tail(std::string_view tail, const std::string& host) {
  const std::size_t last = tail.rfind('-');
  if (last == std::string_view::npos || last == 0) return false;
  const std::size_t before = tail.rfind('-', last - 1);
  const std::string_view pid = before == std::string_view::npos
                                   ? tail.substr(0, last)
                                   : tail.substr(before + 1, last - before - 1);
  const std::string_view made_on =
      before == std::string_view::npos ? std::string_view(host) : tail.substr(0, before);
  return made_on == host && dead_process(pid);
}

}  // namespace

RunFiles::RunFiles() {
  const std::lock_guard lock(g_active_mutex);
  g_active = this;
}

RunFiles::~RunFiles() {
  const std::lock_guard lock(g_active_mutex);
  if (g_active == this) g_active = nullptr;
}

const RunFiles::Entry* RunFiles::find(const std::map<Identity, Entry>& entries,
                                      const Identity& id) {
  const auto it = entries.find(id);
  return it == entries.end() ? nullptr : &it->second;
}

void RunFiles::input(const fs::path& file, const std::string& role) {
  struct stat st {};
  bool exists = false;
  const Identity id = identify(file, st, exists);
  if (!exists) return;  // the reader says that it does not exist
  if (const Entry* out = find(m_outputs, id))
    throw FileConflictError("output " + quoted_path(out->file) + " (" + out->role + ") is the " +
                            role + " " + quoted_path(file) +
                            "; writing it would destroy an input: choose another output path");
  m_inputs.emplace(id, Entry{file, role, id});
}

void RunFiles::output(const fs::path& file, const std::string& role) {
  struct stat st {};
  bool exists = false;
  const Identity id = identify(file, st, exists);
  if (!exists && ::stat(file.c_str(), &st) != 0 && errno == ELOOP)
    throw FileConflictError("output " + quoted_path(file) + " (" + role + ") is a symlink loop");
  if (exists && !S_ISREG(st.st_mode))
    throw FileConflictError("output " + quoted_path(file) + " (" + role + ") is " +
                            file_type_phrase(st.st_mode) +
                            ": relrad writes only regular files, which it would put in its place");
  if (const Entry* in = find(m_inputs, id))
    throw FileConflictError("output " + quoted_path(file) + " (" + role + ") is the " + in->role +
                            " " + quoted_path(in->file) +
                            "; writing it would destroy an input: choose another output path");
  if (const Entry* out = find(m_outputs, id))
    throw FileConflictError("output " + quoted_path(file) + " (" + role + ") is also the output " +
                            quoted_path(out->file) + " (" + out->role +
                            "): one run would write it twice");
  m_outputs.emplace(id, Entry{file, role, id});
}

void RunFiles::prepare_outputs() const {
  // Once per folder: the stale temporaries, and whether it takes new files.
  std::set<std::string> folders;
  std::set<std::pair<dev_t, ino_t>> swept;
  for (const auto& [id, out] : m_outputs) {
    const fs::path folder = folder_of(out.file);
    if (!folders.insert(folder.string()).second) continue;
    struct stat st {};
    if (::stat(folder.c_str(), &st) == 0 && swept.insert({st.st_dev, st.st_ino}).second)
      remove_stale_temporaries(folder);
    check_output_writable(out.file);
  }
}

void note_run_input(const fs::path& file, const std::string& role) {
  const std::lock_guard lock(g_active_mutex);
  if (g_active) g_active->input(file, role);
}

int remove_stale_temporaries(const fs::path& folder) {
  const std::string host = temporary_host_name();
  const std::string marker = ".relrad-tmp-";
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::size_t at = name.find(marker);
    if (name.empty() || name[0] != '.' || at == std::string::npos) continue;
    if (!stale_tail(std::string_view(name).substr(at + marker.size()), host)) continue;
    std::error_code ignored;
    if (fs::remove(it->path(), ignored)) ++removed;
  }
  return removed;
}

}  // namespace relrad
