// libFuzzer target: scene JSON text -> load_scene_text. Any input must give a Scene or an
// InputError; anything else (crash, sanitizer report, other exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string_view>

#include "io/scene_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  relrad::Diagnostics diagnostics;
  try {
    // Mesh and CSV paths resolve against the bad-scene folder so that seeds naming its files
    // reach the mesh and spectrum readers too.
    // At most 1,000 patches (300 by default): under ASan a default 10,000-patch scene takes
    // 10-35 s to mesh, past the 30 s per-input timeout on a busy machine (found by fuzz_scene);
    // smaller meshes run the same code.
    relrad::SceneLimits limits;
    limits.max_patch_count = 1000;
    limits.default_patch_count = 300;
    relrad::load_scene_text(text, "fuzz.json", RELRAD_SOURCE_DIR "/tests/scenes/bad", diagnostics,
                            limits);
  } catch (const relrad::InputError&) {
    // The expected outcome for bad input.
  }
  return 0;
}
