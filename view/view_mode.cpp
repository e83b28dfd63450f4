#include "view/view_mode.hpp"

#include <array>

namespace relrad {

namespace {

struct ModeEntry {
  ViewMode mode;
  const char* name;
  ModeLaw law;
};

constexpr std::array<ModeEntry, 5> modes{{
    {ViewMode::Full, "full", {5, true, 4}},
    {ViewMode::Geometry, "geometry", {0, false, 0}},
    {ViewMode::Doppler, "doppler", {0, true, 0}},
    {ViewMode::Searchlight, "searchlight", {4, false, 4}},
    {ViewMode::Chang1996, "chang1996", {1, true, 1}},
}};

const ModeEntry& entry(ViewMode mode) {
  for (const ModeEntry& e : modes) {
    if (e.mode == mode) return e;
  }
  return modes.front();  // not reached: every enumerator is in the table
}

}  // namespace

ModeLaw mode_law(ViewMode mode) { return entry(mode).law; }

const char* to_string(ViewMode mode) { return entry(mode).name; }

std::optional<ViewMode> parse_view_mode(std::string_view name) {
  for (const ModeEntry& e : modes) {
    if (name == e.name) return e.mode;
  }
  return std::nullopt;
}

}  // namespace relrad
