#include "io/cli/observer_options.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "io/diagnostics.hpp"
#include "io/guards/resource_guard.hpp"
#include "mesh/geometric_range.hpp"

namespace relrad {

namespace {

void parse_size(const std::string& text, int& width, int& height, const char* where) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra))
    throw CLI::ValidationError(where, "must be WIDTHxHEIGHT, e.g. 640x480, got \"" + text + "\"");
  if (w < 1 || h < 1 || w > 32768 || h > 32768)
    throw CLI::ValidationError(where, "each side must be in 1..32768, got " + text);
  width = w;
  height = h;
}

/// Reads the observer JSON file (same keys as the options, see README) into spec.
void apply_observer_file(const std::filesystem::path& file, CameraSpec& spec) {
  Diagnostics d;
  const std::string name = file.string();
  std::ifstream in(file);
  if (!in) {
    d.error(name, "", "cannot open observer file");
    throw InputError(d);
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in, nullptr, true, true);
  } catch (const nlohmann::json::parse_error& e) {
    d.error(name, "byte " + std::to_string(e.byte), e.what());
    throw InputError(d);
  } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range: "1e999" overflows
    d.error(name, "", e.what());
    throw InputError(d);
  }
  auto vec = [&](const char* key, Eigen::Vector3d& out) {
    if (!j.contains(key)) return false;
    const auto& v = j[key];
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
      d.error(name, std::string("/") + key, "must be an array of three numbers");
      return false;
    }
    // 1e999 parses as infinity.
    if (!std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()) ||
        !std::isfinite(v[2].get<double>())) {
      d.error(name, std::string("/") + key, "values must be finite numbers");
      return false;
    }
    out = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    return true;
  };
  static const char* known[] = {"position", "beta", "look_at", "forward", "up", "fov_deg", "size", "spp", "seed"};
  for (const auto& [key, value] : j.items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) d.error(name, "/" + key, "unknown key \"" + key + "\"");
  }
  // Points (m) must be inside the geometric range: rays start there (Embree, single precision).
  auto point = [&](const char* key, Eigen::Vector3d& out) {
    if (!vec(key, out)) return false;
    const std::string why = point_range_problem(out);
    if (!why.empty()) d.error(name, std::string("/") + key, why);
    return why.empty();
  };
  point("position", spec.position_m);
  vec("beta", spec.beta);
  Eigen::Vector3d target;
  if (point("look_at", target)) spec.look_at_m = target;
  vec("forward", spec.forward);
  vec("up", spec.up);
  if (j.contains("fov_deg")) {
    if (!j["fov_deg"].is_number()) d.error(name, "/fov_deg", "must be a number");
    else spec.vertical_fov_deg = j["fov_deg"].get<double>();
  }
  if (j.contains("size")) {
    try {
      parse_size(j["size"].is_string() ? j["size"].get<std::string>() : "?", spec.width, spec.height, "size");
    } catch (const CLI::ValidationError& e) {
      d.error(name, "/size", e.what());
    }
  }
  if (j.contains("spp")) {
    const auto& spp = j["spp"];
    const bool ok = spp.is_number_integer() && spp.get<long long>() >= 1 && spp.get<long long>() <= 65536;
    spec.samples_per_pixel = ok ? spp.get<int>() : 1;
    if (!ok) d.error(name, "/spp", "must be an integer in 1..65536");
  }
  if (j.contains("seed")) {
    if (j["seed"].is_number_unsigned()) spec.seed = j["seed"].get<std::uint64_t>();
    else d.error(name, "/seed", "must be an integer >= 0");
  }
  if (!(spec.beta.norm() < 1.0)) d.error(name, "/beta", "|beta| must be < 1");
  if (!(spec.vertical_fov_deg > 0 && spec.vertical_fov_deg < 180))
    d.error(name, "/fov_deg", "must be in (0, 180) degrees");
  if (d.has_errors()) throw InputError(d);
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
  app.add_option("--position", a.position, "Observer position x,y,z in the scene frame, m")->delimiter(',');
  app.add_option("--beta", a.beta, "Observer velocity bx,by,bz in the scene frame, units of c")->delimiter(',');
  app.add_option("--threads", a.threads, "Worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  if (!camera_options) return;
  app.add_option("--look-at", a.look_at, "Scene point x,y,z (m) at the image centre")->delimiter(',');
  app.add_option("--forward", a.forward, "Viewing direction of the image centre, observer frame")->delimiter(',');
  app.add_option("--up", a.up, "Up direction, observer frame")->delimiter(',');
  a.camera_options = {app.add_option("--fov", a.fov_deg, "Vertical field of view, degrees in (0, 180)"),
                      app.add_option("--size", a.size, "Image size WIDTHxHEIGHT in pixels"),
                      app.add_option("--spp", a.spp, "Samples per pixel (stratified jitter)"),
                      app.add_option("--seed", a.seed, "Seed of the pixel jitter")};
}

CameraSpec observer_spec(const ObserverArgs& a) {
  CameraSpec spec;
  if (!a.observer_file.empty()) apply_observer_file(a.observer_file, spec);
  if (!a.position.empty()) spec.position_m = point_option(a.position, "--position");
  if (!a.beta.empty()) spec.beta = vector_option(a.beta, "--beta");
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
  if (applies(0)) spec.vertical_fov_deg = a.fov_deg;
  if (applies(1)) parse_size(a.size, spec.width, spec.height, "--size");
  if (applies(2)) spec.samples_per_pixel = a.spp;
  if (applies(3)) spec.seed = a.seed;
  if (!(spec.beta.norm() < 1.0))
    throw CLI::ValidationError("--beta", "|beta| must be < 1 (the speed of light is 1)");
  if (!(spec.vertical_fov_deg > 0.0 && spec.vertical_fov_deg < 180.0))
    throw CLI::ValidationError("--fov", "must be in (0, 180) degrees");
  if (spec.samples_per_pixel < 1 || spec.samples_per_pixel > 65536)
    throw CLI::ValidationError("--spp", "must be in 1..65536");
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
  std::vector<MemoryItem> items = image_memory(spec.width, spec.height, channels);
  for (MemoryItem& item : items) {
    item.bytes *= images;
    if (images > 1) item.what += " x " + std::to_string(images) + " frames rendered at once";
  }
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
  app.add_option("--wavelengths", a.wavelengths, "Observed wavelengths (nm) for spectral output")
      ->delimiter(',');
}

ShadingOptions shading_options(const ShadingArgs& a) {
  ShadingOptions o;
  o.mode = *parse_view_mode(a.mode);
  o.truncate = a.truncate;
  if (a.sky == "uniform") {
    if (!(a.sky_value >= 0.0)) throw CLI::ValidationError("--sky-value", "must be >= 0");
    o.sky = Spectrum::uniform(a.sky_value);
  } else if (a.sky == "blackbody") {
    if (!(a.sky_value > 0.0)) throw CLI::ValidationError("--sky-value", "temperature must be > 0 K");
    o.sky = Spectrum::blackbody(a.sky_value);
  }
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
