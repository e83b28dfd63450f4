// relrad view SOLUTION.vtp [observer options] -o IMAGE.exr|.png: one picture of one observer.
#include <filesystem>
#include <iostream>
#include <memory>

#include "io/atomic_file.hpp"
#include "io/cli.hpp"
#include "io/image_file.hpp"
#include "io/observer_options.hpp"
#include "io/progress.hpp"
#include "io/solution_file.hpp"

namespace relrad {

namespace {

struct ViewArgs {
  std::filesystem::path solution;
  std::vector<std::filesystem::path> outputs;
  ObserverArgs observer;
  ShadingArgs shading;
  DisplayArgs display;
  bool quiet = false;
};

/// The PNG exposure: explicit, or the key of the same view at rest (a small copy suffices:
/// the log-average barely depends on resolution).
double exposure_for(const ViewArgs& args, const SceneView& view, const CameraSpec& spec,
                    const ShadingOptions& shading, Quantity quantity) {
  if (args.display.exposure) return *args.display.exposure;
  CameraSpec rest = spec;
  rest.beta = Eigen::Vector3d::Zero();
  int scale = std::max(1, std::max(spec.width, spec.height) / 320);
  rest.width = std::max(1, spec.width / scale);
  rest.height = std::max(1, spec.height / scale);
  rest.samples_per_pixel = 1;
  ShadingOptions rest_shading = shading;
  rest_shading.spectral_nm.clear();
  return auto_exposure(render(view, Camera(rest), rest_shading), quantity);
}

int run_view(const ViewArgs& args) {
  std::filesystem::path inputs[] = {args.solution};
  for (const auto& out : args.outputs) {
    check_output_path(out, inputs);
    if (!is_image_path(out))
      throw CLI::ValidationError("-o", out.string() + ": use a .exr or .png file name");
  }
  CameraSpec spec = observer_spec(args.observer);
  ShadingOptions shading = shading_options(args.shading);
  Solution solution = read_solution(args.solution);
  SceneView view(solution);
  Camera camera(spec);

  ProgressBar progress(args.quiet);
  RenderedImage image = render(view, camera, shading, [&](double f) { progress.update("render", f); });
  progress.done();

  ToneSettings tone;
  tone.quantity = *parse_quantity(args.display.quantity);
  tone.curve = *parse_tone_curve(args.display.tone);
  auto metadata = observer_metadata(spec, shading);
  metadata.emplace_back("solution", args.solution.string());
  bool need_exposure = false;
  for (const auto& out : args.outputs) need_exposure |= out.extension() != ".exr";
  if (need_exposure) tone.exposure = exposure_for(args, view, spec, shading, tone.quantity);
  for (const auto& out : args.outputs) {
    write_image(out, image, tone, metadata);
    if (!args.quiet) std::cout << "wrote " << out.string() << '\n';
  }
  return exit_ok;
}

}  // namespace

CommandAction add_view_command(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  app.add_option("solution", args->solution, "Solution file from relrad solve (.vtp)")
      ->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", args->outputs, "Image(s) to write: .exr (absolute, linear) or .png")
      ->required();
  add_observer_options(app, args->observer);
  add_shading_options(app, args->shading);
  add_display_options(app, args->display);
  app.add_flag("-q,--quiet", args->quiet, "No progress bar");
  return [args] { return run_view(*args); };
}

}  // namespace relrad
