// make_reference: a Monte Carlo path-traced reference of a scene's reflected radiosity at
// stratified points, independent of the solver (see tests/scenes/reference/README.md).
//   make_reference SCENE.json -o OUT.csv [--points 4000] [--paths 65536] [--seed 1] [--threads 0]
//                  [--point-seed S]
//   make_reference --validate        (two exact checks; exit 1 if one fails)
// Built with the tests, run by hand.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "io/formats/scene/scene_reader.hpp"
#include "tests/bench/reference_tracer.hpp"

namespace {

using namespace relrad;
using namespace relrad::reference;
namespace fs = std::filesystem;

/// The scene as relrad reads it, but with its input triangles: meshing patch_size 0 (and no
/// shape's own patch_size), whatever the file asks for.
Scene load_input_triangles(const std::string& text, const std::string& name, const fs::path& dir) {
  nlohmann::json root = nlohmann::json::parse(text, nullptr, true, /*ignore_comments=*/true);
  nlohmann::json meshing = {{"patch_size", 0}};
  if (root.contains("meshing") && root["meshing"].contains("sharp_angle_deg"))
    meshing["sharp_angle_deg"] = root["meshing"]["sharp_angle_deg"];
  root["meshing"] = meshing;
  for (nlohmann::json& shape : root["shapes"]) shape.erase("patch_size");
  Diagnostics diagnostics;
  try {
    return load_scene_text(root.dump(), name, dir, diagnostics);
  } catch (const InputError& e) {
    e.diagnostics().print(std::cerr);
    throw;
  }
}

struct Run {
  std::vector<SamplePoint> points;
  std::vector<PointEstimate> estimates;
  double seconds = 0, noise_rel_l2 = 0;
  long long total_paths = 0;
  std::uint64_t point_seed = 1;
};

/// sqrt(sum w se^2) / sqrt(sum w R^2) over the points.
double noise_rel_l2(const Run& run) {
  double se2 = 0, r2 = 0;
  for (std::size_t k = 0; k < run.points.size(); ++k) {
    const PointEstimate& e = run.estimates[k];
    se2 += run.points[k].weight_m2 * e.standard_error * e.standard_error;
    r2 += run.points[k].weight_m2 * e.reflected_w_m2 * e.reflected_w_m2;
  }
  return r2 > 0 ? std::sqrt(se2 / r2) : 0.0;
}

Run trace_points(const Scene& scene, std::vector<SamplePoint> points, const TraceOptions& options,
                 bool progress) {
  const ReferenceTracer tracer(scene);
  Run run;
  run.points = std::move(points);
  run.estimates.resize(run.points.size());
  std::atomic<int> done{0};
  const int count = static_cast<int>(run.points.size());
  const auto start = std::chrono::steady_clock::now();
  tbb::parallel_for(0, count, [&](int k) {
    run.estimates[k] = tracer.estimate(run.points[k], static_cast<std::uint64_t>(k), options);
    run.estimates[k].lit = tracer.lit_fraction(run.points[k]);
    const int d = ++done;
    if (progress && d % std::max(1, count / 20) == 0) {
      const std::chrono::duration<double> t = std::chrono::steady_clock::now() - start;
      std::fprintf(stderr, "  %d / %d points, %.0f s\n", d, count, t.count());
    }
  });
  const std::chrono::duration<double> t = std::chrono::steady_clock::now() - start;
  run.seconds = t.count();
  const int per_batch = (options.paths + options.batches - 1) / options.batches;
  run.total_paths = static_cast<long long>(count) * per_batch * options.batches;
  run.noise_rel_l2 = noise_rel_l2(run);
  return run;
}

std::string repo_relative(const std::string& path) {
  const fs::path rel = fs::absolute(path).lexically_normal().lexically_relative(RELRAD_SOURCE_DIR);
  return rel.empty() || *rel.begin() == ".." ? path : rel.string();
}

void write_csv(const std::string& file, const std::string& scene_path, const Scene& scene,
               const Run& run, const TraceOptions& options) {
  std::ofstream out(file);
  const int bins = scene.grid.bins();
  char line[256];
  out << "# relrad path-traced reference (tests/bench/make_reference.cpp)\n"
      << "# scene: " << repo_relative(scene_path) << "\n";
  std::snprintf(line, sizeof line, "# points: %zu, paths_per_point: %lld, seed: %llu, total_paths: %lld, seconds: %.1f\n",
                run.points.size(), run.total_paths / static_cast<long long>(run.points.size()),
                static_cast<unsigned long long>(options.seed), run.total_paths, run.seconds);
  out << line;
  if (run.point_seed != options.seed) out << "# point_seed: " << run.point_seed << '\n';
  std::snprintf(line, sizeof line, "# noise_rel_l2: %.5f\n# bins: %d\n# bin_edges_nm:", run.noise_rel_l2, bins);
  out << line;
  for (double e : scene.grid.edges_nm()) out << ' ' << std::setprecision(12) << e;
  out << "\nsurface,x_m,y_m,z_m,nx,ny,nz,weight_m2,edge_m,rel_se,lit,clear_m";
  for (int b = 0; b < bins; ++b) out << ",B" << b;
  out << '\n' << std::setprecision(9);
  const BinnedMaterials binned = bin_materials(scene);
  for (std::size_t k = 0; k < run.points.size(); ++k) {
    const SamplePoint& p = run.points[k];
    const PointEstimate& e = run.estimates[k];
    out << scene.mesh.surface_names()[p.surface];
    for (double v : {p.x.x(), p.x.y(), p.x.z(), p.n.x(), p.n.y(), p.n.z(), p.weight_m2, p.edge_m})
      out << ',' << v;
    out << ',' << (e.reflected_w_m2 > 0 ? e.standard_error / e.reflected_w_m2 : 0.0);
    out << ',' << e.lit << ',' << p.clear_m;
    const int material = scene.mesh.material(p.face);
    for (int b = 0; b < bins; ++b) out << ',' << binned.rho(material, b) * e.irradiance[b];
    out << '\n';
  }
  if (!out) throw std::runtime_error("cannot write " + file);
}

/// Irradiance at x (normal n) from a uniform Lambertian polygon of radiance 1, by Lambert's
/// contour integral: E = 1/2 |sum_i beta_i n . (r_i x r_i+1) / |r_i x r_i+1||, beta_i the angle
/// between r_i and r_i+1 (r_i = v_i - x). W m^-2 per unit radiance.
double polygon_irradiance(const Eigen::Vector3d& x, const Eigen::Vector3d& n,
                          const std::vector<Eigen::Vector3d>& polygon) {
  double sum = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector3d a = polygon[i] - x, b = polygon[(i + 1) % polygon.size()] - x;
    const Eigen::Vector3d c = a.cross(b);
    sum += std::atan2(c.norm(), a.dot(b)) * n.dot(c) / c.norm();
  }
  return 0.5 * std::abs(sum);
}

/// Area-weighted relative L2 distance of the points' R from exact, the relative error of the
/// area mean, and the largest |z| in standard errors; prints them. Passes if the mean is within
/// tolerance, the L2 distance within what the noise explains (or tolerance), and, for z_limit > 0,
/// every point within z_limit standard errors (not meaningful where next-event estimation has
/// heavy tails: the batch means are then far from normal).
bool compare(const char* what, const Run& run, const std::vector<double>& exact, double tolerance,
             double z_limit) {
  double d2 = 0, r2 = 0, z_max = 0, sum = 0, sum_exact = 0;
  for (std::size_t k = 0; k < run.points.size(); ++k) {
    const double w = run.points[k].weight_m2, r = run.estimates[k].reflected_w_m2;
    d2 += w * (r - exact[k]) * (r - exact[k]);
    r2 += w * exact[k] * exact[k];
    sum += w * r, sum_exact += w * exact[k];
    z_max = std::max(z_max, std::abs(r - exact[k]) / run.estimates[k].standard_error);
  }
  const double rel_l2 = std::sqrt(d2 / r2), mean_rel = sum / sum_exact - 1.0;
  const bool ok = (z_limit <= 0 || z_max < z_limit) && std::abs(mean_rel) < tolerance &&
                  rel_l2 < std::max(tolerance, 2.0 * run.noise_rel_l2);
  std::printf("%s: %zu points, %lld paths, %.1f s: rel. L2 error %.2e (noise %.2e), area mean "
              "%+.2e, max |z| %.2f -> %s\n",
              what, run.points.size(), run.total_paths, run.seconds, rel_l2, run.noise_rel_l2,
              mean_rel, z_max, ok ? "ok" : "FAILED");
  return ok;
}

/// (a) One emitting 0.5 m square 0.5 m above a 1 m receiving square: direct light only against
/// the contour integral, at 64+ points of the receiver (reflectance 0.5, L_e = 1 everywhere).
bool validate_direct() {
  const std::string text = R"({"format_version": 1, "wavelengths": {"min_nm": 400, "max_nm": 700, "bins": 2},
    "materials": {"grey": {"reflectance": 0.5}, "lamp": {"reflectance": 0, "emission": 1}},
    "shapes": [
      {"type": "rectangle", "name": "receiver", "corner": [-0.5, -0.5, 0], "u": [1, 0, 0], "v": [0, 1, 0], "material": "grey"},
      {"type": "rectangle", "name": "lamp", "corner": [-0.25, -0.25, 0.5], "u": [0, 0.5, 0], "v": [0.5, 0, 0], "material": "lamp"}]})";
  const Scene scene = load_input_triangles(text, "direct.json", ".");
  const std::vector<Eigen::Vector3d> lamp = {
      {-0.25, -0.25, 0.5}, {-0.25, 0.25, 0.5}, {0.25, 0.25, 0.5}, {0.25, -0.25, 0.5}};
  TraceOptions options;
  options.paths = 16 * 64 * 64;
  options.max_bounces = 0;
  const Run run = trace_points(scene, sample_points(scene, bin_materials(scene), 64, 7, false), options, false);
  std::vector<double> exact;
  for (const SamplePoint& p : run.points)  // R = sum_b width_b rho E = 300 nm x 0.5 x E
    exact.push_back(300.0 * 0.5 * polygon_irradiance(p.x, p.n, lamp));
  return compare("validate (a) direct light vs contour integral", run, exact, 1e-3, 5.0);
}

/// (b) A closed inward sphere (radius 1 m, tessellated: a closed polyhedron), every face emitting
/// L_e = 1 (exitance E = pi) and reflecting rho = 0.5: radiosity is E / (1 - rho) everywhere, so
/// reflected R = sum_b width_b rho E / (1 - rho) = 300 pi; absorbed power (1 - rho) H A equals
/// the emitted E A. (A box would do as well in theory, but next-event estimation at points near
/// its edges, beside another emitting face, has a 1/distance^2 variance.)
bool validate_furnace() {
  const std::string text = R"({"format_version": 1, "wavelengths": {"min_nm": 400, "max_nm": 700, "bins": 2},
    "materials": {"glow": {"reflectance": 0.5, "emission": 1}},
    "shapes": [{"type": "sphere", "name": "sphere", "center": [0, 0, 0], "radius": 1, "inward": true, "material": "glow"}]})";
  const Scene scene = load_input_triangles(text, "furnace.json", ".");
  TraceOptions options;
  options.paths = 16 * 32 * 32;
  const Run run = trace_points(scene, sample_points(scene, bin_materials(scene), 96, 7, true), options, false);
  const BinnedMaterials binned = bin_materials(scene);
  double absorbed = 0, area = 0;  // W, m^2
  for (std::size_t k = 0; k < run.points.size(); ++k) {
    absorbed += run.points[k].weight_m2 * 0.5 * (binned.width_nm * run.estimates[k].irradiance).sum();
    area += run.points[k].weight_m2;
  }
  std::printf("validate (b) furnace: absorbed / emitted power = %.6f\n",
              absorbed / (std::numbers::pi * 300.0 * area));
  return compare("validate (b) closed-sphere furnace vs E / (1 - rho)", run,
                 std::vector<double>(run.points.size(), 300.0 * std::numbers::pi), 1e-3, 0.0);
}

/// The grid and every material's bin averages, so a scene's binning can be checked by eye.
void print_bins(const Scene& scene, const BinnedMaterials& binned) {
  std::printf("bin edges (nm):");
  for (double e : scene.grid.edges_nm()) std::printf(" %.9f", e);
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    std::printf("\n  %-8s rho:", scene.materials[m].name.c_str());
    for (double v : binned.rho.row(m)) std::printf(" %.9f", v);
    std::printf("  L_e:");
    for (double v : binned.radiance.row(m)) std::printf(" %.9g", v);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Path-traced reference radiosity at stratified points (tests/scenes/reference)"};
  std::string scene_file, output;
  int points = 4000, threads = 0;
  TraceOptions options;
  bool validate = false;
  app.add_option("scene", scene_file, "scene JSON");
  app.add_option("-o,--output", output, "CSV to write");
  app.add_option("--points", points, "at least this many points")->capture_default_str()->check(CLI::Range(1, 100000000));
  app.add_option("--paths", options.paths, "paths per point (rounded up to a multiple of 16)")->capture_default_str()->check(CLI::Range(16, 1 << 30));
  app.add_option("--seed", options.seed, "random seed")->capture_default_str();
  std::optional<std::uint64_t> point_seed;
  app.add_option("--point-seed", point_seed,
                 "seed of the points (default: --seed); another --seed at the same points checks the noise");
  app.add_option("--threads", threads, "threads (0: all)")->check(CLI::NonNegativeNumber);
  app.add_flag("--validate", validate, "run the two exact checks first");
  CLI11_PARSE(app, argc, argv);
  if (!validate && (scene_file.empty() || output.empty())) {
    std::cerr << "need SCENE.json and -o OUT.csv (or --validate)\n" << app.help();
    return 2;
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  try {
    if (validate) {
      const bool a = validate_direct(), b = validate_furnace();
      if (!a || !b) return 1;
    }
    if (scene_file.empty()) return 0;
    std::ifstream in(scene_file);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) throw std::runtime_error("cannot read " + scene_file);
    const Scene scene = load_input_triangles(text.str(), scene_file, fs::path(scene_file).parent_path());
    const BinnedMaterials binned = bin_materials(scene);
    print_bins(scene, binned);
    std::vector<SamplePoint> sampled = sample_points(scene, binned, points, point_seed.value_or(options.seed), false);
    std::printf("%s: %d triangles, %d bins, %zu points, %d paths each\n", scene_file.c_str(),
                scene.mesh.face_count(), scene.grid.bins(), sampled.size(), options.paths);
    Run run = trace_points(scene, std::move(sampled), options, true);
    run.point_seed = point_seed.value_or(options.seed);
    write_csv(output, scene_file, scene, run, options);
    std::printf("%lld paths in %.1f s: %.3g paths/s; noise_rel_l2 %.5f -> %s\n", run.total_paths,
                run.seconds, run.total_paths / run.seconds, run.noise_rel_l2, output.c_str());
  } catch (const std::exception& e) {
    std::cerr << "make_reference: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
