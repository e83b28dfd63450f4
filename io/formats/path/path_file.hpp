// The fly-through path file (JSON): the observer's worldline in the scene frame, how the camera
// points along it and when frames are taken. Format: see the README ("Fly-through paths").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "view/worldline.hpp"

namespace relrad {

/// Largest frame count a path may ask for: 100,000 frames is 55 minutes at 30 fps. Every frame's
/// pose is checked when the path is read, and fly's bookkeeping visits every frame, so the
/// count bounds the work of every run, even one rendering a single frame.
inline constexpr int max_frame_count = 100000;

/// Version of the path format read_path understands.
inline constexpr int path_format_version = 1;

/// A parsed path file.
struct FlyPath {
  Worldline worldline;
  CameraOrientation orientation;
  FrameSchedule schedule;
  /// The file name as given, for logs.
  std::string source_file;
};

/// Read and check a path file. Every problem (syntax, unknown or missing keys, wrong types,
/// |beta| >= 1 anywhere, keyframe times not increasing, frames past the end of the path, more
/// than max_frame_count frames, a frame whose camera cannot be posed) is reported as
/// file:/json/pointer and thrown together as InputError.
///
/// {
///   "format_version": 1,
///   "worldline": {"type": "uniform", "start_m": [x, y, z], "start_time_s": 0,
///                 "beta": [bx, by, bz]}
///              | {"type": "hyperbolic", "start_m": [...], "start_time_s": 0,
///                 "direction": [nx, ny, nz], "acceleration_m_s2": a, "initial_beta": b0}
///              | {"type": "keyframes", "keyframes": [{"time_s": t, "position_m": [...]}, ...]},
///   "camera": {"orientation": "velocity" | "fixed" | "look_at",
///              "forward": [...], "up": [...], "look_at_m": [...]},
///   "frames": {"count": N, "duration_s": T, "step": "proper_time" | "scene_time"}
/// }
/// start_time_s defaults to 0, initial_beta to 0 (signed, along direction), camera to
/// velocity with up +y (forward, default +z, is used while the observer is at rest), step to
/// proper_time; duration_s is required except for keyframes, where it defaults to the whole
/// path in the chosen time.
FlyPath read_path(const std::filesystem::path& file);

/// read_path for text in memory; name stands for the file in messages (the fuzz target).
FlyPath read_path_text(std::string_view text, const std::string& name);

}  // namespace relrad
