// relrad fly SOLUTION.vtp PATH.json -o DIR [--frames A:B]: a fly-through along a worldline.
// Every frame's files are written atomically and its JSON sidecar last, so a frame is complete
// exactly when all its files are present; reruns skip complete frames, and frames.json and the
// .pvd collections are rebuilt from the sidecars present, so shards add up to a single run.
#include <spawn.h>
#include <sys/wait.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "io/guards/atomic_file.hpp"
#include "io/cli/cli.hpp"
#include "io/formats/fields/fields_file.hpp"
#include "io/formats/image/image_file.hpp"
#include "io/cli/observer_options.hpp"
#include "io/formats/path/path_file.hpp"
#include "io/cli/progress.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/formats/solution/solution_file.hpp"

extern char** environ;

namespace relrad {

namespace {

namespace fs = std::filesystem;

struct FlyArgs {
  fs::path solution, path, out_dir;
  std::string frames;  // "A:B", half-open
  ObserverArgs observer;
  ShadingArgs shading;
  DisplayArgs display;
  bool exr = false, fields = false, apparent = false, mp4 = false, collect = false, quiet = false;
  double fps = 30.0, apparent_angle_deg = 0.5;
};

/// Names of a frame's files, in DIR.
struct FrameFiles {
  std::vector<std::string> outputs;  // images and fields; the sidecar comes last
  std::string sidecar;
};

std::string numbered(const char* stem, int frame, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06d%s", stem, frame, ext);
  return name;
}

FrameFiles frame_files(const FlyArgs& a, int k) {
  FrameFiles f;
  f.outputs.push_back(numbered("frame", k, ".png"));
  if (a.exr) f.outputs.push_back(numbered("frame", k, ".exr"));
  if (a.fields) f.outputs.push_back(numbered("fields", k, ".vtp"));
  if (a.apparent) f.outputs.push_back(numbered("apparent", k, ".vtp"));
  f.sidecar = numbered("frame", k, ".json");
  return f;
}

bool complete(const fs::path& dir, const FrameFiles& f) {
  if (!fs::exists(dir / f.sidecar)) return false;
  for (const auto& name : f.outputs)
    if (!fs::exists(dir / name)) return false;
  return true;
}

/// The whole file; a file that cannot be read is a bad input (exit 1), named.
std::string file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!in.good() && !in.eof()) {
    Diagnostics d;
    d.error(file.string(), "", fs::exists(file) ? "cannot read the file" : "the file does not exist");
    throw InputError(d);
  }
  return bytes;
}

/// A hash of everything that decides the contents of a frame's files: the bytes of the solution
/// and path files and every option that changes them. Not --frames, --threads, --quiet, --mp4,
/// nor which files are written (--exr, --fields, --apparent-mesh: a frame lacking one is
/// incomplete and rendered again). Each sidecar records it, so a rerun skips only frames made
/// the same way.
std::string settings_fingerprint(const FlyArgs& a) {
  const ObserverArgs& o = a.observer;
  const ShadingArgs& sh = a.shading;
  nlohmann::json s;
  s["inputs"] = {fnv1a_hex(file_bytes(a.solution)), fnv1a_hex(file_bytes(a.path))};
  s["observer"] = {o.fov_deg, o.size, o.spp, o.seed};
  s["shading"] = {sh.mode, sh.truncate, sh.sky, sh.sky_value, sh.wavelengths};
  s["display"] = {a.display.quantity, a.display.tone, a.display.exposure.value_or(0.0)};
  s["apparent_angle_deg"] = a.apparent_angle_deg;
  s["version"] = RELRAD_VERSION;
  return fnv1a_hex(s.dump());
}

/// Complete frames among `frames` whose sidecar records other settings: they cannot be kept (a
/// rerun would mix two sequences) nor silently replaced (they may be another job's), so the
/// run stops and names them.
void check_settings(const fs::path& dir, const std::vector<int>& frames, const FlyArgs& a,
                    const std::string& fingerprint) {
  Diagnostics found;
  for (int k : frames) {
    const fs::path sidecar = dir / frame_files(a, k).sidecar;
    const nlohmann::json side = nlohmann::json::parse(file_bytes(sidecar), nullptr, false);
    if (side.is_object() && side.value("settings", std::string()) == fingerprint) continue;
    if (found.error_count() < 5)
      found.error(sidecar.string(), "",
                  "frame was rendered from another solution, path or options; render into a new "
                  "output folder, or delete the old frames");
    else if (found.error_count() == 5)
      found.error(dir.string(), "", "... and more frames like these");
  }
  if (found.has_errors()) throw InputError(found);
}

/// Removes what a killed run left of the frames about to be rendered: their temporaries
/// (".<stem>.relrad-tmp-*", see temporary_path_for). Other frames' temporaries may belong to a
/// shard running now, so they are left alone.
void remove_temporaries(const fs::path& dir, const std::vector<FrameFiles>& frames) {
  std::set<std::string> stems;
  for (const FrameFiles& f : frames) {
    for (const auto& name : f.outputs) stems.insert(fs::path(name).stem().string());
    stems.insert(fs::path(f.sidecar).stem().string());
  }
  const std::string marker = ".relrad-tmp-";
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const auto at = name.find(marker);
    if (name.empty() || name[0] != '.' || at == std::string::npos) continue;
    if (stems.count(name.substr(1, at - 1))) fs::remove(entry.path());
  }
}

/// Half-open frame range "A:B" (either end may be omitted), clipped to [0, count).
std::pair<int, int> frame_range(const std::string& text, int count) {
  if (text.empty()) return {0, count};
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw CLI::ValidationError("--frames", "must be A:B (half-open, from 0)");
  auto number = [&](const std::string& s, int fallback) {
    if (s.empty()) return fallback;
    size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
    }
    if (used != s.size() || v < 0)
      throw CLI::ValidationError("--frames", "A and B must be integers >= 0");
    return v;
  };
  const int a = number(text.substr(0, colon), 0),
            b = std::min(number(text.substr(colon + 1), count), count);
  if (a > b) throw CLI::ValidationError("--frames", "A must not exceed B");
  return {a, b};
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// Exposure for the PNGs of the whole sequence: fixed, or the key of frame 0 seen at rest (a
/// copy of at most 320 pixels a side suffices: the log-average barely depends on resolution).
double sequence_exposure(const FlyArgs& a, const SceneView& view, const CameraSpec& first,
                         const ShadingOptions& shading, Quantity quantity) {
  if (a.display.exposure) return *a.display.exposure;
  return rest_exposure(view, first, shading, quantity);
}

struct Sequence {
  const FlyArgs& args;
  const FlyPath& path;
  const SceneView& view;
  const std::vector<WorldlineState>& states;
  CameraSpec base;
  ShadingOptions shading;
  ToneSettings tone;
  ImageMetadata metadata;
  std::string fingerprint;  // settings_fingerprint, recorded in every sidecar

  void render_frame(int k) const {
    const fs::path& dir = args.out_dir;
    const FrameFiles files = frame_files(args, k);
    const WorldlineState& s = states[k];
    const Camera camera(frame_camera(s, path.orientation, base));
    ImageMetadata meta = observer_metadata(camera.spec(), shading);
    meta.insert(meta.end(), metadata.begin(), metadata.end());
    meta.emplace_back("frame", std::to_string(k));
    nlohmann::json side;
    side["frame"] = k;
    side["t_s"] = s.t_s;
    side["tau_s"] = s.tau_s;
    side["position_m"] = vec(s.position_m);
    side["beta"] = vec(s.beta);
    side["gamma"] = s.gamma;
    side["forward"] = vec(camera.forward());
    side["up"] = vec(camera.up());
    side["files"] = files.outputs;
    side["settings"] = fingerprint;
    const RenderedImage image = render(view, camera, shading);
    for (const auto& name : files.outputs)
      if (is_image_path(name)) write_image(dir / name, image, tone, meta);
    FieldMetadata field_meta(meta.begin(), meta.end());
    field_meta.emplace_back("tau_s", nlohmann::json(s.tau_s).dump());
    ApparentMeshOptions mesh_options;
    mesh_options.max_edge_angle_deg = args.apparent_angle_deg;
    write_observer_files(view, camera, shading, tone,
                         args.fields ? dir / numbered("fields", k, ".vtp") : fs::path(),
                         args.apparent ? dir / numbered("apparent", k, ".vtp") : fs::path(),
                         field_meta, mesh_options);
    write_file_atomically(dir / files.sidecar, [&](const fs::path& tmp) {
      std::ofstream out(tmp);
      out << side.dump(2) << '\n';
      if (!out.flush()) throw OutputError("cannot write '" + (dir / files.sidecar).string() + "'");
    });
  }
};

/// frames.json and the .pvd collections from every sidecar present: a pure function of them.
int collect(const FlyArgs& a, const FlyPath& path) {
  const int count = path.schedule.count;
  nlohmann::json frames = nlohmann::json::array();
  std::vector<CollectionEntry> fields, apparent;
  for (int k = 0; k < count; ++k) {
    std::ifstream in(a.out_dir / numbered("frame", k, ".json"));
    if (!in) continue;
    nlohmann::json side = nlohmann::json::parse(in, nullptr, false);
    if (side.is_discarded()) continue;
    const double tau = side.value("tau_s", 0.0);
    for (const auto& name : side.value("files", std::vector<std::string>{})) {
      if (name.rfind("fields_", 0) == 0) fields.push_back({tau, name});
      if (name.rfind("apparent_", 0) == 0) apparent.push_back({tau, name});
    }
    frames.push_back(side);
  }
  nlohmann::json log;
  log["format_version"] = 1;
  log["frame_count"] = count;
  log["frames_present"] = frames.size();
  log["complete"] = static_cast<int>(frames.size()) == count;
  log["step"] =
      path.schedule.step == FrameSchedule::Step::ProperTime ? "proper_time" : "scene_time";
  log["units"] = {{"t_s", "s (scene frame)"},          {"tau_s", "s (observer proper time)"},
                  {"position_m", "m (scene frame)"},   {"beta", "c (scene frame)"},
                  {"forward", "unit, observer frame"}, {"up", "unit, observer frame"}};
  log["frames"] = frames;
  write_file_atomically(a.out_dir / "frames.json", [&](const fs::path& tmp) {
    std::ofstream out(tmp);
    out << log.dump(2) << '\n';
    if (!out.flush())
      throw OutputError("cannot write '" + (a.out_dir / "frames.json").string() + "'");
  });
  if (!fields.empty()) write_pvd(a.out_dir / "fields.pvd", fields);
  if (!apparent.empty()) write_pvd(a.out_dir / "apparent.pvd", apparent);
  return static_cast<int>(frames.size());
}

/// Runs ffmpeg (found on PATH) on the PNGs; returns false if it is missing or fails.
bool encode_mp4(const FlyArgs& a) {
  bool ok = false;
  try {
    write_file_atomically(a.out_dir / "fly.mp4", [&](const fs::path& tmp) {
      std::ostringstream rate;
      rate << a.fps;
      std::vector<std::string> argv = {"ffmpeg",
                                       "-nostdin",
                                       "-loglevel",
                                       "error",
                                       "-y",
                                       "-framerate",
                                       rate.str(),
                                       "-i",
                                       (a.out_dir / "frame_%06d.png").string(),
                                       "-vf",
                                       "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                       "-c:v",
                                       "libx264",
                                       "-pix_fmt",
                                       "yuv420p",
                                       tmp.string()};
      std::vector<char*> cargs;
      for (auto& s : argv) cargs.push_back(s.data());
      cargs.push_back(nullptr);
      pid_t pid = 0;
      int status = 0;
      if (posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, cargs.data(), environ) != 0 ||
          waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw OutputError("ffmpeg failed");
      ok = true;
    });
  } catch (const OutputError&) {
    return false;
  }
  return ok;
}

int run_fly(const FlyArgs& a) {
  const FlyPath path = read_path(a.path);
  const std::vector<WorldlineState> states = frame_states(path.worldline, path.schedule);
  const auto [first, last] = frame_range(a.frames, path.schedule.count);
  fs::create_directories(a.out_dir);
  std::vector<int> todo, done_before;
  std::vector<FrameFiles> todo_files;
  for (int k = first; k < last && !a.collect; ++k)
    if (FrameFiles f = frame_files(a, k); !complete(a.out_dir, f)) {
      todo.push_back(k);
      todo_files.push_back(f);
    } else {
      done_before.push_back(k);
    }
  const std::string fingerprint =
      a.collect ? std::string() : settings_fingerprint(a);
  check_settings(a.out_dir, done_before, a, fingerprint);
  remove_temporaries(a.out_dir, todo_files);

  if (!todo.empty()) {
    const fs::path inputs[] = {a.solution, a.path};
    check_output_path(a.out_dir / "frames.json", inputs);
    const Solution solution = read_solution(a.solution);
    const SceneView view(solution);
    Sequence seq{a,  path, view, states, observer_spec(a.observer), shading_options(a.shading),
                 {}, {}, fingerprint};
    // Frames render side by side, one per thread (below).
    check_render_memory(seq.base, seq.shading,
                        static_cast<int>(std::min<std::size_t>(
                            todo.size(), static_cast<std::size_t>(
                                             tbb::this_task_arena::max_concurrency()))));
    seq.tone.quantity = *parse_quantity(a.display.quantity);
    seq.tone.curve = *parse_tone_curve(a.display.tone);
    seq.tone.exposure =
        sequence_exposure(a, view, frame_camera(states[0], path.orientation, seq.base), seq.shading,
                          seq.tone.quantity);
    seq.metadata = {{"solution", a.solution.filename().string()},
                    {"path", a.path.filename().string()}};
    ProgressBar progress(a.quiet);
    std::atomic<int> done{0};
    progress.update("frames", 0.0);
    // One frame per task; each render is itself parallel, and running frames side by side
    // keeps the cores busy while another frame encodes and writes its files.
    tbb::parallel_for(size_t{0}, todo.size(), [&](size_t i) {
      seq.render_frame(todo[i]);
      progress.update("frames", static_cast<double>(++done) / todo.size());
    });
    progress.done();
  }
  const int present = collect(a, path);
  if (!a.quiet && a.collect)
    std::cout << "collected " << present << " of " << path.schedule.count << " frames in "
              << a.out_dir.string() << '\n';
  else if (!a.quiet)
    std::cout << "rendered " << todo.size() << " frames (" << (last - first - todo.size())
              << " already complete); " << present << " of " << path.schedule.count
              << " frames in " << a.out_dir.string() << '\n';
  if (a.mp4) {
    if (present < path.schedule.count)
      std::cerr << "Warning: not all frames are present yet; no mp4 written\n";
    else if (!encode_mp4(a))
      std::cerr << "Warning: ffmpeg is not installed or failed; no mp4 written\n";
    else if (!a.quiet)
      std::cout << "wrote " << (a.out_dir / "fly.mp4").string() << '\n';
  }
  return exit_ok;
}

}  // namespace

CommandAction add_fly_command(CLI::App& app) {
  auto a = std::make_shared<FlyArgs>();
  // No CLI::ExistingFile: a missing input is a bad input (exit 1), reported by its reader.
  app.add_option("solution", a->solution, "Solution file from relrad solve (.vtp)")->required();
  app.add_option("path", a->path, "Path file (JSON): worldline, camera orientation, frames")
      ->required();
  app.add_option("-o,--output", a->out_dir, "Output folder")->required();
  app.add_option("--frames", a->frames, "Render only frames A..B-1 (half-open, from 0)");
  app.add_option("--fov", a->observer.fov_deg, "Vertical field of view, degrees in (0, 180)");
  app.add_option("--size", a->observer.size, "Image size WIDTHxHEIGHT in pixels");
  app.add_option("--spp", a->observer.spp, "Samples per pixel (stratified jitter)");
  app.add_option("--seed", a->observer.seed, "Seed of the pixel jitter (the same for every frame)");
  add_shading_options(app, a->shading);
  add_display_options(app, a->display);
  app.add_flag("--exr", a->exr, "Also write each frame as OpenEXR (absolute, linear)");
  app.add_flag("--fields", a->fields,
               "Also write each frame's per-patch fields (.vtp) and fields.pvd");
  app.add_flag("--apparent-mesh", a->apparent,
               "Also write each frame's apparent mesh and apparent.pvd");
  app.add_option("--apparent-angle", a->apparent_angle_deg,
                 "Apparent mesh: largest angle an edge may subtend as seen, degrees")
      ->check(CLI::PositiveNumber);
  app.add_flag("--mp4", a->mp4, "Encode fly.mp4 with ffmpeg once all frames are present");
  app.add_option("--fps", a->fps, "Frame rate of the mp4")->check(CLI::PositiveNumber);
  app.add_flag("--collect", a->collect,
               "Only rebuild frames.json and the .pvd files from the frames present");
  app.add_option("--threads", a->observer.threads,
                 "Worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  app.add_flag("-q,--quiet", a->quiet, "No progress bar or summary");
  return [a] { return run_fly(*a); };
}

}  // namespace relrad
