#include "io/cli/observer_options.hpp"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "io/diagnostics.hpp"
#include "io/formats/image/image_file.hpp"
#include "io/formats/observer/observer_file.hpp"
#include "io/guards/resource_guard.hpp"
#include "mesh/geometric_range.hpp"

namespace relrad {

namespace {

/// The command-line option and observer-file key that set each camera field a
/// CameraSpecProblem can name, in the order to blame them.
struct Source {
  const char* option;
  const char* key;
};

std::vector<Source> sources_of(const std::string& field) {
  if (field == "look_at_m") return {{"--look-at", "look_at"}, {"--position", "position"}};
  if (field == "forward") return {{"--forward", "forward"}, {"--look-at", "look_at"}};
  if (field == "up") return {{"--up", "up"}, {"--forward", "forward"}, {"--look-at", "look_at"}};
  if (field == "beta") return {{"--beta", "beta"}};
  if (field == "vertical_fov_deg") return {{"--fov", "fov_deg"}};
  if (field == "samples_per_pixel") return {{"--spp", "spp"}};
  if (field == "film") return {{"--size", "size"}};
  return {{"--position", "position"}};
}

bool given_on_command_line(const ObserverArgs& a, const std::string& option) {
  if (option == "--look-at") return !a.look_at.empty();
  if (option == "--position") return !a.position.empty();
  if (option == "--forward") return !a.forward.empty();
  if (option == "--up") return !a.up.empty();
  if (option == "--beta") return !a.beta.empty();
  return true;
}

/// A combination of values no camera can use: a usage error naming the option given on the
/// command line, or a bad input naming the observer file and key, whichever set the value.
[[noreturn]] void refuse(const CameraSpecProblem& problem, const ObserverArgs& a,
                         const ObserverFile& file) {
  const std::vector<Source> sources = sources_of(problem.field);
  for (const Source& s : sources)
    if (given_on_command_line(a, s.option)) throw CLI::ValidationError(s.option, problem.reason);
  for (const Source& s : sources)
    if (file.keys.count(s.key)) {
      Diagnostics d;
      d.error(file.file, std::string("/") + s.key, problem.reason);
      throw InputError(d);
    }
  throw CLI::ValidationError(sources.front().option, problem.reason);
}

void check_option(const std::string& problem, const char* option) {
  if (!problem.empty()) throw CLI::ValidationError(option, problem);
}

}  // namespace

Eigen::Vector3d vector_option(const std::vector<double>& v, const std::string& option) {
  if (v.size() != 3) throw CLI::ValidationError(option, "needs three numbers x,y,z");
  for (double x : v)
    if (!std::isfinite(x)) throw CLI::ValidationError(option, "values must be finite");
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d point_option(const std::vector<double>& v, const std::string& option) {
  const Eigen::Vector3d p = vector_option(v, option);
  if (const std::string why = point_range_problem(p); !why.empty())
    throw CLI::ValidationError(option, why);
  return p;
}

void add_observer_options(CLI::App& app, ObserverArgs& a, bool camera_options) {
  app.add_option("--observer", a.observer_file, "Observer JSON file (options below override it)");
  app.add_option("--position", a.position, "Observer position x,y,z in the scene frame, m")
      ->delimiter(',')
      ->default_str("0,0,0");
  app.add_option("--beta", a.beta, "Observer velocity bx,by,bz in the scene frame, units of c")
      ->delimiter(',')
      ->default_str("0,0,0");
  app.add_option("--threads", a.threads, "Worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  if (!camera_options) return;
  app.add_option("--look-at", a.look_at, "Scene point x,y,z (m) at the image centre (default: none, --forward)")
      ->delimiter(',');
  app.add_option("--forward", a.forward, "Viewing direction of the image centre, observer frame")
      ->delimiter(',')
      ->default_str("0,0,1");
  app.add_option("--up", a.up, "Up direction, observer frame")
      ->delimiter(',')
      ->default_str("0,1,0");
  a.camera_options = {app.add_option("--fov", a.fov_deg, "Vertical field of view, degrees in (0, 180)"),
                      app.add_option("--size", a.size, "Image size WIDTHxHEIGHT in pixels"),
                      app.add_option("--spp", a.spp, "Samples per pixel (correlated multi-jittered); 16 gives edges within 0.08 px RMS"),
                      app.add_option("--seed", a.seed, "Seed of the pixel jitter")};
}

CameraSpec observer_spec(const ObserverArgs& a) {
  CameraSpec spec;
  spec.samples_per_pixel = default_samples_per_pixel;  // what an observer file without spp gets
  ObserverFile file;
  if (!a.observer_file.empty()) file = read_observer_file(a.observer_file, spec);
  if (!a.position.empty()) spec.position_m = point_option(a.position, "--position");
  if (!a.beta.empty()) {
    spec.beta = vector_option(a.beta, "--beta");
    check_option(beta_problem(spec.beta), "--beta");
  }
  if (!a.look_at.empty()) spec.look_at_m = point_option(a.look_at, "--look-at");
  if (!a.forward.empty()) {
    spec.forward = vector_option(a.forward, "--forward");
    spec.look_at_m.reset();
  }
  if (!a.up.empty()) spec.up = vector_option(a.up, "--up");
  // Without an observer file every value (given or default) applies; with one, only those given.
  auto applies = [&](int k) {
    return a.observer_file.empty() || (a.camera_options[k] && a.camera_options[k]->count() > 0);
  };
  if (applies(0)) {
    check_option(fov_problem(a.fov_deg), "--fov");
    spec.vertical_fov_deg = a.fov_deg;
  }
  if (applies(1)) check_option(parse_size(a.size, spec.width, spec.height), "--size");
  if (applies(2)) {
    check_option(spp_problem(a.spp), "--spp");
    spec.samples_per_pixel = a.spp;
  }
  if (applies(3)) {
    const auto seed = parse_seed(a.seed);
    if (!seed) throw CLI::ValidationError("--seed", std::string(seed_rule) + ", got " + a.seed);
    spec.seed = *seed;
  }
  if (const auto problem = camera_spec_problem(spec)) refuse(*problem, a, file);
  check_memory("an image of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                   " pixels",
               image_memory(spec.width, spec.height, 0, !image_writer_loaded()));
  if (a.threads > 0) {
    // One limit for the whole run (render, exposure pass, frames); replaced if called again.
    static std::optional<tbb::global_control> limit;
    limit.reset();
    limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(a.threads));
  }
  return spec;
}

void check_render_memory(const CameraSpec& spec, const ShadingOptions& shading, int images) {
  const double channels = static_cast<double>(shading.spectral_nm.size());
  std::vector<MemoryItem> items = image_memory(spec.width, spec.height, channels, false);
  for (MemoryItem& item : items) {
    item.bytes *= images;
    if (images > 1) item.what += " x " + std::to_string(images) + " frames rendered at once";
  }
  if (!image_writer_loaded()) items.push_back(image_memory(0, 0, 0, true).back());  // once
  check_memory("an image of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                   " pixels with " + std::to_string(shading.spectral_nm.size()) +
                   " spectral channels",
               items);
}

void add_shading_options(CLI::App& app, ShadingArgs& a) {
  app.add_option("--mode", a.mode, "full | geometry | doppler | searchlight | chang1996")
      ->check(CLI::IsMember({"full", "geometry", "doppler", "searchlight", "chang1996"}));
  app.add_flag("--truncate", a.truncate,
               "Count scene wavelengths outside the solution's grid as zero instead of failing");
  app.add_option("--sky", a.sky, "Background at rest in the scene: black | uniform | blackbody")
      ->check(CLI::IsMember({"black", "uniform", "blackbody"}));
  app.add_option("--sky-value", a.sky_value,
                 "uniform: spectral radiance W m^-2 sr^-1 nm^-1; blackbody: temperature K");
  app.add_option("--wavelengths", a.wavelengths, "Observed wavelengths (nm) for spectral output (default: none)")
      ->delimiter(',');
}

ShadingOptions shading_options(const ShadingArgs& a) {
  ShadingOptions o;
  o.mode = *parse_view_mode(a.mode);
  o.truncate = a.truncate;
  check_option(sky_value_problem(a.sky, a.sky_value), "--sky-value");
  if (a.sky == "uniform") o.sky = Spectrum::uniform(a.sky_value);
  if (a.sky == "blackbody") o.sky = Spectrum::blackbody(a.sky_value);
  for (double nm : a.wavelengths)
    if (!(nm > 0.0 && std::isfinite(nm))) throw CLI::ValidationError("--wavelengths", "must be > 0 nm");
  o.spectral_nm = a.wavelengths;
  return o;
}

double rest_exposure(const SceneView& view, const CameraSpec& spec, const ShadingOptions& shading,
                     Quantity quantity) {
  CameraSpec rest = spec;
  rest.beta = Eigen::Vector3d::Zero();
  const int scale = std::max(1, std::max(spec.width, spec.height) / 320);
  rest.width = std::max(1, spec.width / scale);
  rest.height = std::max(1, spec.height / scale);
  rest.samples_per_pixel = 1;
  ShadingOptions rest_shading = shading;
  rest_shading.spectral_nm.clear();
  return auto_exposure(render(view, Camera(rest), rest_shading), quantity);
}

ToneSettings colour_tone(const ToneSettings& tone, const SceneView& view, const CameraSpec& spec,
                         const ShadingOptions& shading) {
  if (tone.quantity == Quantity::Colour) return tone;
  ToneSettings colour = tone;
  colour.quantity = Quantity::Colour;
  colour.exposure = rest_exposure(view, spec, shading, Quantity::Colour);
  return colour;
}

void add_display_options(CLI::App& app, DisplayArgs& a, bool self_exposure) {
  app.add_option("--quantity", a.quantity, "PNG shows: colour | total (grey total radiance, Eq. 15)")
      ->check(CLI::IsMember({"colour", "color", "total"}));
  app.add_option("--tone", a.tone, "PNG tone curve: clamp | reinhard | filmic")
      ->check(CLI::IsMember({"clamp", "reinhard", "filmic"}));
  app.add_option("--exposure", a.exposure,
                 "PNG exposure: display value per cd m^-2 (colour) or per W m^-2 sr^-1 (total); "
                 "default: automatic from the same view at beta = 0")
      ->check(CLI::PositiveNumber);
  if (self_exposure)
    app.add_option("--auto-exposure", a.auto_exposure,
                   "Without --exposure: rest (the same view at beta = 0, so brightening shows) "
                   "or self (this image's own key, so colours show)")
        ->check(CLI::IsMember({"rest", "self"}));
}

void add_apparent_angle_option(CLI::App& app, ApparentMeshOptions& options) {
  app.add_option("--apparent-angle", options.max_edge_angle_deg,
                 "Apparent mesh: a patch edge is split until each piece, as seen, bends by at "
                 "most this angle (degrees) from the straight chord between its ends")
      ->check(CLI::PositiveNumber);
}

/// The shortest text that reads back as the same double (nlohmann's Grisu form).
static std::string number_text(double x) { return nlohmann::json(x).dump(); }

static std::string vec_text(const Eigen::Vector3d& v) {
  return number_text(v[0]) + "," + number_text(v[1]) + "," + number_text(v[2]);
}

std::vector<std::pair<std::string, std::string>> observer_metadata(const CameraSpec& spec,
                                                                   const ShadingOptions& shading) {
  std::vector<std::pair<std::string, std::string>> m;
  m.emplace_back("observer:position_m", vec_text(spec.position_m));
  m.emplace_back("observer:beta", vec_text(spec.beta));
  if (spec.look_at_m) m.emplace_back("observer:look_at_m", vec_text(*spec.look_at_m));
  else m.emplace_back("observer:forward", vec_text(spec.forward));
  m.emplace_back("observer:up", vec_text(spec.up));
  m.emplace_back("observer:vertical_fov_deg", number_text(spec.vertical_fov_deg));
  m.emplace_back("observer:samples_per_pixel", std::to_string(spec.samples_per_pixel));
  m.emplace_back("observer:seed", std::to_string(spec.seed));
  m.emplace_back("mode", to_string(shading.mode));
  m.emplace_back("truncate", shading.truncate ? "yes" : "no");
  m.emplace_back("version", RELRAD_VERSION);
  return m;
}

}  // namespace relrad
