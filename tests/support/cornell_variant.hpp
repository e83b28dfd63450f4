// The example Cornell box (examples/cornell_box/cornell_box.json) with another patch count and
// bin count and without its "solver" section, for benchmarks that sweep sizes. Header-only:
// bench_solve and bench_memory share it.
#pragma once

#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

namespace relrad::bench {

/// The example's directory (its mesh and CSV files are named relative to it).
inline std::string cornell_dir() { return RELRAD_SOURCE_DIR "/examples/cornell_box/"; }

/// The scene text at `patches` patches (its "meshing" object replaced) and `bins` bins over
/// max_beta 0.9 (0: the default width), the "solver" section dropped, so the solve runs at the
/// caller's settings. Throws std::runtime_error when the example no longer has the objects
/// replaced: a silent no-op would benchmark another scene.
inline std::string cornell_variant_text(int patches, int bins) {
  std::ifstream in(cornell_dir() + "cornell_box.json");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const auto replace = [&s](const std::string& pattern, const std::string& with) {
    const std::regex re(pattern);
    if (!std::regex_search(s, re))
      throw std::runtime_error("examples/cornell_box/cornell_box.json: no match for " + pattern);
    s = std::regex_replace(s, re, with, std::regex_constants::format_first_only);
  };
  replace(R"("meshing": \{[^}]*\})", "\"meshing\": {\"patch_count\": " + std::to_string(patches) + "}");
  replace(R"("wavelengths": \{[^}]*\})",
          bins > 0 ? "\"wavelengths\": {\"max_beta\": 0.9, \"bins\": " + std::to_string(bins) + "}"
                   : std::string("\"wavelengths\": {\"max_beta\": 0.9}"));
  replace(R"("solver": \{[^}]*\},)", "");
  return s;
}

}  // namespace relrad::bench
