// Shared by the io tests that run the CLI (test_robust_*.cpp, test_bad_input_catalogue.cpp,
// test_view_cli.cpp, test_fly_cli.cpp): running the relrad
// binary as a user does, scratch folders, and snapshots of a folder's files to prove that a
// failed command left its inputs untouched and wrote nothing (no output, no temporary).
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace relrad::robust {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code;       ///< -1 if killed by a signal (a crash)
  std::string output;  ///< stdout and stderr
};

/// Run a shell command line, capturing stdout and stderr together.
inline CliRun run_command(const std::string& command_line) {
  FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

/// Run `relrad arguments` through the shell with env ("NAME=value ...") prefixed.
inline CliRun run_relrad(const std::string& arguments, const std::string& env = "") {
  return run_command(env + " " + RELRAD_BINARY + " " + arguments);
}

inline std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

/// The pid of a process that has ended (a forked child, waited for), for temporaries that a
/// killed run would leave.
inline pid_t dead_pid() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  int status = 0;
  waitpid(pid, &status, 0);
  return pid;
}

/// A fresh folder under the system's temporary folder, removed with everything in it.
struct TempFolder {
  fs::path path;
  explicit TempFolder(const std::string& name)
      : path(fs::temp_directory_path() /
             ("relrad-robust-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempFolder() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

/// Every regular file below folder (relative path -> bytes).
inline std::map<std::string, std::string> snapshot(const fs::path& folder) {
  std::map<std::string, std::string> files;
  // error_code forms: a folder may hold symlink loops and FIFOs (the catalogue's special files).
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    if (entry.is_regular_file(ec))
      files[fs::relative(entry.path(), folder).string()] = read_bytes(entry.path());
  return files;
}

/// Names in a snapshot, one per line, for failure messages.
inline std::string names(const std::map<std::string, std::string>& files) {
  std::string text;
  for (const auto& [name, bytes] : files) text += "  " + name + "\n";
  return text;
}

/// A closed sphere (radius 1 m, seen from inside) that emits and reflects: the smallest scene
/// that exercises meshing, links, iterations and rendering. patch_count and bins set its size.
inline std::string sphere_scene(int patch_count, int bins, bool emitting = true) {
  std::ostringstream s;
  s << "{\"format_version\": 1,\n"
    << " \"wavelengths\": {\"max_beta\": 0.5, \"bins\": " << bins << "},\n"
    << " \"meshing\": {\"patch_count\": " << patch_count << "},\n"
    << " \"materials\": {\"wall\": {\"reflectance\": 0.5"
    << (emitting ? ", \"emission\": {\"type\": \"blackbody\", \"temperature_k\": 3000}" : "")
    << "}},\n"
    << " \"shapes\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 1, "
       "\"inward\": true, \"material\": \"wall\"}]}\n";
  return s.str();
}

}  // namespace relrad::robust
