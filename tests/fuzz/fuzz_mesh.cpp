// libFuzzer target: mesh file bytes -> read_mesh_file. The first byte picks the format (OBJ, PLY,
// OFF, STL), the rest is written to a temporary file of that extension (the readers take paths).
// Any input must give parts or diagnostics; a crash, sanitizer report or exception is a bug.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "io/formats/mesh/mesh_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relrad::fuzz_on_one_thread();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto& formats = relrad::supported_mesh_extensions();
  const std::string ext = formats[data[0] % formats.size()];
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("relrad-fuzz-mesh-" + std::to_string(::getpid()) + ext);
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  relrad::Diagnostics diagnostics;
  relrad::read_mesh_file(file, "fuzz" + ext, diagnostics);
  std::filesystem::remove(file);
  return 0;
}
