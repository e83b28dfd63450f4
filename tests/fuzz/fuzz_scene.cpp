// libFuzzer target: scene JSON text -> load_scene_text. Any input must give a Scene or an
// InputError; anything else (crash, sanitizer report, other exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string_view>

#include "io/formats/scene/scene_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relrad::fuzz_on_one_thread();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  relrad::Diagnostics diagnostics;
  try {
    // Mesh and CSV paths resolve against the bad-scene folder so that seeds naming its files
    // reach the mesh and spectrum readers too.
    relrad::load_scene_text(text, "fuzz.json", RELRAD_SOURCE_DIR "/tests/scenes/bad", diagnostics,
                            relrad::fuzz_scene_limits());
  } catch (const relrad::InputError&) {
    // The expected outcome for bad input.
  }
  return 0;
}
