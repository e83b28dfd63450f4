// relrad view SOLUTION.vtp [observer options] -o IMAGE.exr|.png: one picture of one observer.
#include <filesystem>
#include <iostream>
#include <memory>

#include "io/guards/atomic_file.hpp"
#include "io/cli/cli.hpp"
#include "io/formats/fields/fields_file.hpp"
#include "io/formats/image/image_file.hpp"
#include "io/cli/observer_options.hpp"
#include "io/cli/progress.hpp"
#include "io/formats/solution/solution_file.hpp"

namespace relrad {

namespace {

struct ViewArgs {
  std::filesystem::path solution;
  std::vector<std::filesystem::path> outputs;
  ObserverArgs observer;
  ShadingArgs shading;
  DisplayArgs display;
  bool quiet = false;
  std::filesystem::path fields, apparent_mesh;  // optional .vtp outputs (io/formats/fields/fields_file.hpp)
};

/// The PNG exposure: explicit, from the image itself, or from the same view at rest.
double exposure_for(const ViewArgs& args, const SceneView& view, const CameraSpec& spec,
                    const ShadingOptions& shading, const RenderedImage& image, Quantity quantity) {
  if (args.display.exposure) return *args.display.exposure;
  if (args.display.auto_exposure == "self") return auto_exposure(image, quantity);
  return rest_exposure(view, spec, shading, quantity);
}

int run_view(const ViewArgs& args) {
  std::filesystem::path inputs[] = {args.solution};
  for (const auto& out : args.outputs) {
    check_output_path(out, inputs);
    if (!is_image_path(out))
      throw CLI::ValidationError("-o", out.string() + ": use a .exr or .png file name");
  }
  for (const auto& out : {args.fields, args.apparent_mesh})
    if (!out.empty()) check_output_path(out, inputs);
  CameraSpec spec = observer_spec(args.observer);
  ShadingOptions shading = shading_options(args.shading);
  Solution solution = read_solution(args.solution);
  SceneView view(solution);
  check_render_memory(spec, shading);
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
  need_exposure |= !args.apparent_mesh.empty();
  if (need_exposure) tone.exposure = exposure_for(args, view, spec, shading, image, tone.quantity);
  for (const auto& out : args.outputs) {
    write_image(out, image, tone, metadata);
    if (!args.quiet) std::cout << "wrote " << out.string() << '\n';
  }
  write_observer_files(view, camera, shading, tone, args.fields, args.apparent_mesh,
                       FieldMetadata(metadata.begin(), metadata.end()));
  return exit_ok;
}

}  // namespace

CommandAction add_view_command(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  app.add_option("solution", args->solution, "Solution file from relrad solve (.vtp)")
      ->required();  // a missing file is an input error (exit 1) from read_solution
  app.add_option("-o,--output", args->outputs, "Image(s) to write: .exr (absolute, linear) or .png")
      ->required();
  add_observer_options(app, args->observer);
  add_shading_options(app, args->shading);
  add_display_options(app, args->display, true);
  app.add_flag("-q,--quiet", args->quiet, "No progress bar");
  app.add_option("--fields", args->fields, "Also write per-patch observer fields (.vtp, ParaView)");
  app.add_option("--apparent-mesh", args->apparent_mesh,
                 "Also write the mesh as this observer sees it (.vtp, observer frame, camera axes)");
  return [args] { return run_view(*args); };
}

}  // namespace relrad
