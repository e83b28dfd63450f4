#include "io/formats/path/path_file.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>

#include "io/diagnostics.hpp"
#include "io/formats/json/json_checks.hpp"
#include "io/guards/input_file.hpp"
#include "view/camera.hpp"
#include "mesh/geometric_range.hpp"

namespace relrad {

namespace {

Eigen::Vector3d to_vector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

/// Reads one path document; errors go to the checker's diagnostics.
class PathReader {
 public:
  explicit PathReader(const JsonChecker& check) : m_check(check) {}

  std::optional<FlyPath> read(const JsonNode& root) {
    if (!m_check.expect_object(root)) return std::nullopt;
    m_check.check_keys(root, {"format_version", "description", "worldline", "camera", "frames"});
    if (auto v = m_check.integer(root, "format_version", true); v && *v != path_format_version)
      m_check.error("/format_version", "unsupported version " + std::to_string(*v) +
                                           " (this relrad reads version " +
                                           std::to_string(path_format_version) + ")");
    FlyPath path;
    std::optional<Worldline> worldline;
    if (auto w = m_check.member(root, "worldline", true)) worldline = read_worldline(*w);
    if (auto c = m_check.member(root, "camera", false)) read_camera(*c, path.orientation);
    std::optional<double> duration;
    if (auto f = m_check.member(root, "frames", true)) duration = read_frames(*f, path.schedule);
    if (!worldline || m_check.diagnostics().has_errors()) return std::nullopt;
    path.worldline = *worldline;
    finish_schedule(path, duration);
    if (m_check.diagnostics().has_errors()) return std::nullopt;
    check_every_frame(path);
    return path;
  }

 private:
  /// Turns a WorldlineError into a diagnostic at pointer.
  template <class Make>
  std::optional<Worldline> build(const std::string& pointer, Make make) const {
    try {
      return make();
    } catch (const WorldlineError& e) {
      m_check.error(pointer, e.what());
      return std::nullopt;
    }
  }

  std::optional<Worldline> read_worldline(const JsonNode& w) {
    if (!m_check.expect_object(w)) return std::nullopt;
    auto type = m_check.choice(w, "type", true, {"uniform", "hyperbolic", "keyframes"});
    if (!type) return std::nullopt;
    if (*type == "keyframes") return read_keyframes(w);
    Event start;
    if (auto x = point(w, "start_m", true)) start.x_m = to_vector(*x);
    start.t_s = m_check.number(w, "start_time_s", false).value_or(0.0);
    if (*type == "uniform") {
      m_check.check_keys(w, {"type", "start_m", "start_time_s", "beta"});
      auto beta = m_check.vec3(w, "beta", true);
      if (!beta) return std::nullopt;
      return build(w.pointer + "/beta",
                   [&] { return Worldline::uniform(start, to_vector(*beta)); });
    }
    m_check.check_keys(
        w, {"type", "start_m", "start_time_s", "direction", "acceleration_m_s2", "initial_beta"});
    auto direction = m_check.vec3(w, "direction", true);
    auto a = m_check.number(w, "acceleration_m_s2", true, positive());
    auto b0 = m_check.number(w, "initial_beta", false, between(-1.0, 1.0, false));
    if (b0 && !(*b0 > -1.0)) m_check.error(w.pointer + "/initial_beta", "must be in (-1, 1)");
    if (!direction || !a || m_check.diagnostics().has_errors()) return std::nullopt;
    // Moving backwards first (initial_beta < 0), it turns at rapidity 0: its farthest point back.
    const double phi0 = std::atanh(b0.value_or(0.0));
    if (phi0 < 0.0) m_turn_tau_s = -phi0 * speed_of_light / *a;
    return build(w.pointer + "/direction", [&] {
      return Worldline::hyperbolic(start, to_vector(*direction), *a, b0.value_or(0.0));
    });
  }

  std::optional<Worldline> read_keyframes(const JsonNode& w) const {
    m_check.check_keys(w, {"type", "keyframes"});
    auto list = m_check.member(w, "keyframes", true);
    if (!list) return std::nullopt;
    if (!(*list)->is_array() || (*list)->size() < 2) {
      m_check.error(list->pointer, "must be an array of at least two keyframes");
      return std::nullopt;
    }
    std::vector<Event> keys;
    for (size_t i = 0; i < (*list)->size(); ++i) {
      JsonNode key{&(**list)[i], pointer_append(list->pointer, i)};
      if (!m_check.expect_object(key)) continue;
      m_check.check_keys(key, {"time_s", "position_m"});
      auto t = m_check.number(key, "time_s", true);
      auto x = point(key, "position_m", true);
      if (t && x) keys.push_back(Event{*t, to_vector(*x)});
    }
    if (keys.size() != (*list)->size()) return std::nullopt;
    // Check each step here so that the error points at the keyframe concerned.
    for (size_t i = 1; i < keys.size(); ++i) {
      const std::string where = pointer_append(list->pointer, i);
      const double dt = keys[i].t_s - keys[i - 1].t_s;
      if (!(dt > 0.0)) {
        m_check.error(where + "/time_s", "must be later than the previous keyframe's");
        continue;
      }
      const double speed = (keys[i].x_m - keys[i - 1].x_m).norm() / (speed_of_light * dt);
      if (!(speed < 1.0))
        m_check.error(where + "/position_m",
                      "reaching it from the previous keyframe needs |beta| = " +
                          format_number(speed) + " >= 1 (faster than light)");
    }
    if (m_check.diagnostics().has_errors()) return std::nullopt;
    return build(list->pointer, [&] { return Worldline::keyframes(keys); });
  }

  void read_camera(const JsonNode& c, CameraOrientation& o) const {
    if (!m_check.expect_object(c)) return;
    m_check.check_keys(c, {"orientation", "forward", "up", "look_at_m"});
    auto mode = m_check.choice(c, "orientation", false, {"velocity", "fixed", "look_at"});
    if (mode == "fixed") o.mode = CameraOrientation::Mode::Fixed;
    if (mode == "look_at") o.mode = CameraOrientation::Mode::LookAt;
    if (auto f = m_check.vec3(c, "forward", o.mode == CameraOrientation::Mode::Fixed))
      o.forward = to_vector(*f);
    if (auto u = m_check.vec3(c, "up", false)) o.up = to_vector(*u);
    if (auto p = point(c, "look_at_m", o.mode == CameraOrientation::Mode::LookAt))
      o.look_at_m = to_vector(*p);
    if (!(o.forward.norm() > 0.0)) m_check.error(c.pointer + "/forward", "must not be zero");
    if (!(o.up.norm() > 0.0))
      m_check.error(c.pointer + "/up", "must not be zero");
    else if (o.forward.normalized().cross(o.up.normalized()).norm() < 1e-9)
      m_check.error(c.pointer + "/up", "must not be parallel to forward");
  }

  /// Returns the duration if given.
  std::optional<double> read_frames(const JsonNode& f, FrameSchedule& s) {
    if (!m_check.expect_object(f)) return std::nullopt;
    m_check.check_keys(f, {"count", "duration_s", "step"});
    m_frames_pointer = f.pointer;
    if (auto n = m_check.integer(f, "count", true, between(1, max_frame_count))) s.count = *n;
    if (m_check.choice(f, "step", false, {"proper_time", "scene_time"}) == "scene_time")
      s.step = FrameSchedule::Step::SceneTime;
    return m_check.number(f, "duration_s", false, non_negative());
  }

  void finish_schedule(FlyPath& path, std::optional<double> duration) const {
    const bool proper = path.schedule.step == FrameSchedule::Step::ProperTime;
    const Worldline& w = path.worldline;
    if (!duration && w.kind() != Worldline::Kind::Keyframes) {
      m_check.error(m_frames_pointer + "/duration_s",
                    "is required for uniform and hyperbolic worldlines");
      return;
    }
    const double end = proper ? w.end_proper_time_s() : w.end_time_s() - w.start().t_s;
    path.schedule.duration_s = duration.value_or(end);
    if (path.schedule.duration_s > end * (1.0 + 1e-12)) {
      m_check.error(m_frames_pointer + "/duration_s",
                    "runs past the last keyframe: the path lasts " + format_number(end) + " s of " +
                        (proper ? "proper" : "scene") + " time");
      return;
    }
    check_reach(path);
  }

  /// Every point of the worldline the frames use must be inside the geometric range (rays start
  /// there): the start, the end and, moving backwards first, the turning point (uniform and
  /// hyperbolic motion go along one line, so these are its extremes; keyframe positions were
  /// checked as read, and the path is straight between them).
  void check_reach(const FlyPath& path) const {
    const Worldline& w = path.worldline;
    const bool proper = path.schedule.step == FrameSchedule::Step::ProperTime;
    const double d = path.schedule.duration_s;
    std::vector<std::pair<WorldlineState, std::string>> states = {
        {proper ? w.at_proper_time(d) : w.at_scene_time(w.start().t_s + d),
         m_frames_pointer + "/duration_s"}};
    if (m_turn_tau_s) {
      const WorldlineState turn = w.at_proper_time(*m_turn_tau_s);
      if (proper ? *m_turn_tau_s <= d : turn.t_s <= w.start().t_s + d)
        states.emplace_back(turn, m_frames_pointer + "/duration_s");
    }
    for (const auto& [state, pointer] : states) {
      // A state at an infinite scene time (|beta| reaching 1 in double precision) is named
      // with its frame by check_every_frame; here points beyond the range, overflowing ones
      // included.
      if (!std::isfinite(state.t_s)) continue;
      if (const std::string why = point_range_problem(state.position_m); !why.empty())
        m_check.error(pointer, "the observer gets to where " + why + " (at scene time " +
                                   format_number(state.t_s) + " s)");
    }
  }

  /// A vec3 key holding a point (m): also inside the geometric range.
  std::optional<std::array<double, 3>> point(const JsonNode& object, const char* key,
                                            bool required) const {
    auto p = m_check.vec3(object, key, required);
    if (!p) return p;
    if (const std::string why = point_range_problem(to_vector(*p)); !why.empty()) {
      m_check.error(pointer_append(object.pointer, key), why);
      return std::nullopt;
    }
    return p;
  }

  /// Every frame's observer state and camera pose, now rather than at the frame that fails
  /// mid-run: |beta| may reach 1 in double precision (hyperbolic motion), a velocity-aligned
  /// camera may look along its up direction, a keyframed path may pass through look_at_m. The
  /// first frame at fault is named with the key to change.
  void check_every_frame(const FlyPath& path) const {
    std::vector<WorldlineState> states;
    try {
      states = frame_states(path.worldline, path.schedule);
    } catch (const WorldlineError& e) {
      m_check.error(m_frames_pointer, e.what());
      return;
    }
    const bool fixed_up = path.orientation.mode != CameraOrientation::Mode::Velocity;
    for (std::size_t k = 0; k < states.size(); ++k) {
      const auto problem = camera_spec_problem(frame_camera(states[k], path.orientation, {}));
      if (!problem) continue;
      const std::string when = "frame " + std::to_string(k) + " of " +
                               std::to_string(states.size()) + " (scene time " +
                               format_number(states[k].t_s) + " s): ";
      if (problem->field == "beta" || problem->field == "position_m")
        m_check.error("/worldline", when + "the observer's state cannot be computed (|beta| "
                                           "reaches 1 or the position overflows in double "
                                           "precision); shorten " + m_frames_pointer +
                                           "/duration_s or slow the worldline down");
      else if (problem->field == "look_at_m")
        m_check.error("/camera/look_at_m", when + "the observer passes through the point looked at");
      else
        m_check.error("/camera/up", when + problem->reason +
                                        (fixed_up ? "" : " (the camera looks along the velocity; "
                                                         "up defaults to +y)"));
      return;
    }
  }

  const JsonChecker& m_check;
  std::string m_frames_pointer = "/frames";
  std::optional<double> m_turn_tau_s;  // hyperbolic, initial_beta < 0: proper time of the turn
};

}  // namespace

FlyPath read_path(const std::filesystem::path& file) {
  Diagnostics d;
  const std::string name = file.string();
  const auto text = read_input_file(file, name, max_json_file_bytes, "path file", d);
  if (!text) throw InputError(d);
  return read_path_text(*text, name);
}

FlyPath read_path_text(std::string_view text, const std::string& name) {
  Diagnostics d;
  std::optional<FlyPath> path;
  if (auto root = parse_json_text(text, name, d)) {
    JsonChecker check(name, d);
    path = PathReader(check).read(JsonNode{&*root, ""});
  }
  if (d.has_errors() || !path) {
    if (!d.has_errors()) d.error(name, "", "invalid path file");
    throw InputError(d);
  }
  path->source_file = name;
  return *path;
}

}  // namespace relrad
