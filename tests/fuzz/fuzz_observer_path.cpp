// libFuzzer target: observer and path JSON text -> read_observer_text and read_path_text (the
// same bytes to both: the two formats share the JSON layer and their seeds mix well). Any input
// must give a result or an InputError; anything else (crash, sanitizer report, hang, another
// exception) is a bug. read_path_text checks every frame's pose, so the frame cap
// (max_frame_count) also bounds the time of one input.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/formats/observer/observer_file.hpp"
#include "io/formats/path/path_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relrad::fuzz_on_one_thread();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  relrad::read_observer_and_path(text);
  return 0;
}
