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
#include <sstream>

#include "io/guards/atomic_file.hpp"
#include "io/cli/cli.hpp"
#include "io/formats/fields/fields_file.hpp"
#include "io/formats/image/image_file.hpp"
#include "io/cli/observer_options.hpp"
#include "io/formats/path/path_file.hpp"
#include "io/cli/progress.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/formats/observer/observer_file.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "io/guards/input_file.hpp"
#include "io/guards/run_files.hpp"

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
  double fps = 30.0;
  ApparentMeshOptions apparent_mesh;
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

/// The whole input file (bounded, regular: io/guards/input_file.hpp); a file that cannot be
/// read is a bad input (exit 1), named.
std::string file_bytes(const fs::path& file, std::uint64_t max_bytes, const char* kind) {
  Diagnostics d;
  auto bytes = read_input_file(file, file.string(), max_bytes, kind, d);
  if (!bytes) throw InputError(d);
  return std::move(*bytes);
}

/// A sidecar of this folder, parsed; discarded JSON if it is missing, unreadable, not a
/// regular file or not JSON (the frame is then not complete).
nlohmann::json read_sidecar(const fs::path& file) {
  const auto bytes = read_own_file(file, max_json_file_bytes);
  if (!bytes) return nlohmann::json(nlohmann::json::value_t::discarded);
  return nlohmann::json::parse(*bytes, nullptr, false);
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
  s["inputs"] = {fnv1a_hex(file_bytes(a.solution, max_solution_file_bytes, "solution file")),
                 fnv1a_hex(file_bytes(a.path, max_json_file_bytes, "path file"))};
  s["observer"] = {o.fov_deg, o.size, o.spp, parse_seed(o.seed).value_or(0)};
  s["shading"] = {sh.mode, sh.truncate, sh.sky, sh.sky_value, sh.wavelengths};
  s["display"] = {a.display.quantity, a.display.tone, a.display.exposure.value_or(0.0)};
  s["apparent_angle_deg"] = a.apparent_mesh.max_edge_angle_deg;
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
    const nlohmann::json side = read_sidecar(sidecar);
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

/// Half-open frame range "A:B" (either end may be omitted; B is clipped to count, so that
/// shards of a fixed size cover any path, and a shard that starts past the end is empty: a
/// farm's array may be larger than the path). An empty A:B is a usage error saying which frames
/// exist.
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
  const int a = number(text.substr(0, colon), 0), b = number(text.substr(colon + 1), count);
  const std::string exists = "the path has " + std::to_string(count) + " frame" +
                             (count == 1 ? "" : "s") + ", 0:" + std::to_string(count);
  if (a >= b) throw CLI::ValidationError("--frames", text + " is empty (A must be below B); " + exists);
  if (a >= count) return {count, count};  // a farm shard past the path's end: run_fly says so
  return {a, std::min(b, count)};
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
  ToneSettings file_tone;  // the .vtp display colours' (colour_tone of tone)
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
    // The frame's files appear together, sidecar last, or none of them does.
    OutputBatch batch;
    for (const auto& name : files.outputs)
      if (is_image_path(name)) write_image(dir / name, image, camera, tone, meta);
    FieldMetadata field_meta(meta.begin(), meta.end());
    field_meta.emplace_back("tau_s", nlohmann::json(s.tau_s).dump());
    write_observer_files(view, camera, shading, file_tone,
                         args.fields ? dir / numbered("fields", k, ".vtp") : fs::path(),
                         args.apparent ? dir / numbered("apparent", k, ".vtp") : fs::path(),
                         field_meta, args.apparent_mesh, FileTime{s.tau_s});
    write_file_atomically(dir / files.sidecar, [&](const fs::path& tmp) {
      std::ofstream out(tmp);
      out << side.dump(2) << '\n';
      if (!out.flush()) throw OutputError("cannot write '" + (dir / files.sidecar).string() + "'");
    });
    batch.commit();
  }
};

/// frames.json and the .pvd collections from every sidecar present: a pure function of them.
/// Returns the frames present; written receives the names of the files written.
int collect(const FlyArgs& a, const FlyPath& path, std::vector<std::string>& written) {
  const int count = path.schedule.count;
  nlohmann::json frames = nlohmann::json::array();
  std::vector<CollectionEntry> fields, apparent;
  for (int k = 0; k < count; ++k) {
    nlohmann::json side = read_sidecar(a.out_dir / numbered("frame", k, ".json"));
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
  written.push_back("frames.json");
  if (!fields.empty()) {
    write_pvd(a.out_dir / "fields.pvd", fields);
    written.push_back("fields.pvd");
  }
  if (!apparent.empty()) {
    write_pvd(a.out_dir / "apparent.pvd", apparent);
    written.push_back("apparent.pvd");
  }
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

/// Creates the output folder; refuses one that is a file.
void make_folder(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw OutputError("cannot write into '" + dir.string() + "': it is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create the folder '" + dir.string() + "': " + ec.message());
}

/// Registers every file this run may write: the frames to render and the collected files.
void add_outputs(RunFiles& files, const FlyArgs& a, const std::vector<int>& todo) {
  for (int k : todo) {
    const FrameFiles f = frame_files(a, k);
    for (const auto& name : f.outputs) files.output(a.out_dir / name, "frame " + std::to_string(k));
    files.output(a.out_dir / f.sidecar, "frame " + std::to_string(k) + " sidecar");
  }
  for (const char* name : {"frames.json", "fields.pvd", "apparent.pvd"})
    files.output(a.out_dir / name, "collection");
  if (a.mp4) files.output(a.out_dir / "fly.mp4", "--mp4");
}

/// The "wrote" lines: each kind of frame file once, with the frames written (rendered, in
/// order), then the collected files.
void print_written(const FlyArgs& a, const std::vector<int>& rendered,
                   const std::vector<std::string>& collected) {
  if (!rendered.empty()) {
    const FrameFiles first = frame_files(a, rendered.front()), last = frame_files(a, rendered.back());
    std::vector<std::string> names = first.outputs, final_names = last.outputs;
    names.push_back(first.sidecar);
    final_names.push_back(last.sidecar);
    for (size_t i = 0; i < names.size(); ++i)
      std::cout << "wrote " << (a.out_dir / names[i]).string()
                << (rendered.size() > 1 ? " ... " + final_names[i] : std::string()) << " ("
                << rendered.size() << (rendered.size() == 1 ? " file)\n" : " files)\n");
  }
  for (const std::string& name : collected)
    std::cout << "wrote " << (a.out_dir / name).string() << '\n';
}

int run_fly(const FlyArgs& a) {
  RunFiles files;
  files.input(a.solution, "solution file");
  files.input(a.path, "path file");
  const FlyPath path = read_path(a.path);  // every frame's pose checked
  const std::vector<WorldlineState> states = frame_states(path.worldline, path.schedule);
  const auto [first, last] = frame_range(a.frames, path.schedule.count);
  if (first >= last && !a.collect) {
    // Not an error (fixed-size shards of a farm overshoot short paths), but never silent.
    std::cerr << "relrad fly: --frames " << a.frames << " lies past the path's last frame (the path has "
              << path.schedule.count << " frames, 0:" << path.schedule.count
              << "): nothing to render\n";
    return exit_ok;
  }
  // Usage errors (--seed, --size, --sky-value, ...) before the folder is made or a file read.
  const CameraSpec base = observer_spec(a.observer);
  const ShadingOptions shading = shading_options(a.shading);
  make_folder(a.out_dir);
  std::vector<int> todo, done_before;
  for (int k = first; k < last && !a.collect; ++k)
    (complete(a.out_dir, frame_files(a, k)) ? done_before : todo).push_back(k);
  add_outputs(files, a, todo);
  files.prepare_outputs();  // also removes temporaries that killed runs left
  const std::string fingerprint =
      a.collect ? std::string() : settings_fingerprint(a);
  check_settings(a.out_dir, done_before, a, fingerprint);

  if (!todo.empty()) {
    ProgressBar progress(a.quiet, {{"reading", 0.02}, {"frames", 1.0}});
    progress.update("reading", 0.0);
    const Solution solution = read_solution(a.solution);
    const SceneView view(solution);
    Sequence seq{a, path, view, states, base, shading, {}, {}, {}, fingerprint};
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
    seq.file_tone = a.fields || a.apparent
                        ? colour_tone(seq.tone, view,
                                      frame_camera(states[0], path.orientation, seq.base),
                                      seq.shading)
                        : seq.tone;
    seq.metadata = {{"solution", a.solution.filename().string()},
                    {"path", a.path.filename().string()}};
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
  std::vector<std::string> collected;
  const int present = collect(a, path, collected);
  if (!a.quiet && a.collect)
    std::cout << "collected " << present << " of " << path.schedule.count << " frames in "
              << a.out_dir.string() << '\n';
  else if (!a.quiet)
    std::cout << "rendered " << todo.size() << " frames (" << (last - first - todo.size())
              << " already complete); " << present << " of " << path.schedule.count
              << " frames in " << a.out_dir.string() << '\n';
  if (!a.quiet) print_written(a, todo, collected);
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
  app.add_option("--frames", a->frames, "Render only frames A:B, i.e. A to B-1 (from 0; either end may be left out; "
                 "default: every frame)");
  app.add_option("--fov", a->observer.fov_deg, "Vertical field of view, degrees in (0, 180)");
  app.add_option("--size", a->observer.size, "Image size WIDTHxHEIGHT in pixels");
  app.add_option("--spp", a->observer.spp,
                 "Samples per pixel (correlated multi-jittered); 16 gives edges within 0.08 px RMS");
  app.add_option("--seed", a->observer.seed, "Seed of the pixel jitter (the same for every frame)");
  add_shading_options(app, a->shading);
  add_display_options(app, a->display);
  app.add_flag("--exr", a->exr, "Also write each frame as OpenEXR (absolute, linear)");
  app.add_flag("--fields", a->fields,
               "Also write each frame's per-patch fields (.vtp) and fields.pvd");
  app.add_flag("--apparent-mesh", a->apparent,
               "Also write each frame's apparent mesh and apparent.pvd");
  add_apparent_angle_option(app, a->apparent_mesh);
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
