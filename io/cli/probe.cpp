// relrad probe SOLUTION.vtp --position --beta --direction|--look-at [--wavelengths]: one ray,
// as JSON.
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "io/cli/cli.hpp"
#include "io/cli/observer_options.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "view/aberration.hpp"

namespace relrad {

namespace {

struct ProbeArgs {
  std::filesystem::path solution;
  ObserverArgs observer;
  ShadingArgs shading;
  std::vector<double> direction;  // observer frame
  std::vector<double> look_at;    // scene point, m
};

/// The observer-frame viewing direction: --direction, or the direction in which the observer
/// sees the scene point --look-at (the straight line to it in S, aberrated into S').
Eigen::Vector3d probe_direction(const ProbeArgs& args, const CameraSpec& spec,
                                const Aberration& aberration) {
  if (!args.look_at.empty()) {
    const Eigen::Vector3d to_point = point_option(args.look_at, "--look-at") - spec.position_m;
    if (!(to_point.norm() > 0.0))
      throw CLI::ValidationError("--look-at", "must differ from the observer's position");
    return aberration.view_to_observer(to_point.normalized());
  }
  if (args.direction.empty())
    throw CLI::ValidationError("--direction", "give --direction dx,dy,dz or --look-at x,y,z");
  const Eigen::Vector3d d = vector_option(args.direction, "--direction");
  // stableNorm: 1e300,1e300,0 is a direction too (its plain norm overflows to infinity).
  if (!(d.stableNorm() > 0.0)) throw CLI::ValidationError("--direction", "must be non-zero");
  return d.stableNormalized();
}

nlohmann::json to_json(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

int run_probe(const ProbeArgs& args) {
  CameraSpec spec = observer_spec(args.observer);
  Aberration aberration(spec.beta);
  const Eigen::Vector3d d_observer = probe_direction(args, spec, aberration);
  ShadingOptions shading = shading_options(args.shading);
  if (shading.spectral_nm.empty()) shading.spectral_nm = {450.0, 550.0, 650.0};

  Solution solution = read_solution(args.solution);
  SceneView view(solution);
  Eigen::Vector3d d_scene = aberration.view_to_scene(d_observer);
  double doppler = aberration.doppler_for_view(d_observer);

  Ray ray;
  ray.origin = spec.position_m.cast<float>();
  ray.direction = d_scene.cast<float>();
  Hit hit = view.engine().closest_hit(ray);
  Shader shader(view, spec.beta.norm(), shading);
  Sample s = shader.shade(hit, d_scene, doppler);

  nlohmann::json out;
  out["units"] = {{"position", "m"}, {"spectral_radiance", "W m^-2 sr^-1 nm^-1"},
                  {"luminance", "cd m^-2"}, {"total_radiance", "W m^-2 sr^-1"}};
  out["position_m"] = to_json(spec.position_m);
  out["beta"] = to_json(spec.beta);
  out["gamma"] = aberration.gamma();
  out["mode"] = to_string(shading.mode);
  out["direction_observer"] = to_json(d_observer);
  out["direction_scene"] = to_json(d_scene);
  out["doppler"] = doppler;
  if (hit.face >= 0) {
    Eigen::Vector3d point = spec.position_m + static_cast<double>(hit.t) * d_scene;
    const Scene& scene = solution.scene;
    out["hit"] = {{"patch", hit.face}, {"point_m", to_json(point)}, {"distance_m", hit.t},
                  {"material", scene.materials[scene.mesh.material(hit.face)].name},
                  {"front_side", scene.mesh.normal(hit.face).dot(d_scene) < 0.0}};
  } else {
    out["hit"] = nullptr;
  }
  nlohmann::json spectral = nlohmann::json::array();
  for (size_t k = 0; k < shading.spectral_nm.size(); ++k)
    spectral.push_back({{"wavelength_nm", shading.spectral_nm[k]}, {"radiance", s.spectral[k]}});
  out["spectral_radiance"] = spectral;
  out["xyz"] = to_json(s.xyz);
  out["luminance_cd_m2"] = s.xyz[1];
  out["total_radiance"] = s.total;
  std::cout << out.dump(2) << '\n';
  return exit_ok;
}

}  // namespace

CommandAction add_probe_command(CLI::App& app) {
  auto args = std::make_shared<ProbeArgs>();
  // No CLI::ExistingFile: read_solution reports a missing file as a bad input (exit 1).
  app.add_option("solution", args->solution, "Solution file from relrad solve (.vtp)")->required();
  add_observer_options(app, args->observer, false);
  auto* direction =
      app.add_option("--direction", args->direction, "Viewing direction dx,dy,dz in the observer frame")
          ->delimiter(',');
  app.add_option("--look-at", args->look_at,
                 "Or: the scene point x,y,z (m) to probe, seen where the observer sees it")
      ->delimiter(',')
      ->excludes(direction);
  add_shading_options(app, args->shading);
  return [args] { return run_probe(*args); };
}

}  // namespace relrad
