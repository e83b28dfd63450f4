// libFuzzer target: solution file bytes -> read_solution (through a temporary .vtp file, the
// reader takes a path). Any input must give a Solution or an InputError; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "io/diagnostics.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relrad::fuzz_on_one_thread();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("relrad-fuzz-solution-" + std::to_string(::getpid()) + ".vtp");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    relrad::read_solution(file);
  } catch (const relrad::InputError&) {
    // The expected outcome for bad input.
  }
  std::filesystem::remove(file);
  return 0;
}
