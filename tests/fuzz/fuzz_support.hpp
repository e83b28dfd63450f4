// Settings the libFuzzer targets share, with the unit test that replays their corpora
// (tests/io/test_robust_fuzz_corpus.cpp) where it must read inputs the same way.
#pragma once

#include <tbb/global_control.h>

#include "io/formats/observer/observer_file.hpp"
#include "io/formats/path/path_file.hpp"
#include "io/formats/scene/scene_reader.hpp"

namespace relrad {

/// The limits fuzz_scene reads scenes with: at most 1,000 patches (300 by default). Under ASan a
/// default 10,000-patch scene takes 10-35 s to mesh, past the 30 s per-input timeout on a busy
/// machine (found by fuzz_scene); smaller meshes run the same code.
inline SceneLimits fuzz_scene_limits() {
  SceneLimits limits;
  limits.max_patch_count = 1000;
  limits.default_patch_count = 300;
  return limits;
}

/// Runs everything on the calling thread from now on (called from LLVMFuzzerInitialize). Worker
/// threads would bump the coverage counters concurrently, and lost updates would make which
/// inputs libFuzzer keeps, hence the whole run, differ between runs with one seed (.ci/fuzz
/// relies on a fixed seed giving one run). The parallel code is covered by the sanitizer tests.
inline void fuzz_on_one_thread() {
  static tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
}

/// What fuzz_observer_path does with one input (and the corpus replay test): text as an
/// observer file, then as a path file. Returns how many of the two it was valid as; a bad input
/// is an InputError, which must carry at least one error.
inline int read_observer_and_path(std::string_view text) {
  int valid = 0;
  Diagnostics diagnostics;
  CameraSpec spec;
  read_observer_text(text, "fuzz_observer.json", spec, diagnostics);
  valid += diagnostics.has_errors() ? 0 : 1;
  try {
    read_path_text(text, "fuzz_path.json");
    ++valid;
  } catch (const InputError& e) {
    if (!e.diagnostics().has_errors()) __builtin_trap();  // an InputError without an error
  }
  return valid;
}

}  // namespace relrad
