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
#include "io/guards/run_files.hpp"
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
  ApparentMeshOptions apparent;
};

/// The PNG exposure: explicit, from the image itself, or from the same view at rest.
double exposure_for(const ViewArgs& args, const SceneView& view, const CameraSpec& spec,
                    const ShadingOptions& shading, const RenderedImage& image, Quantity quantity) {
  if (args.display.exposure) return *args.display.exposure;
  if (args.display.auto_exposure == "self") return auto_exposure(image, quantity);
  return rest_exposure(view, spec, shading, quantity);
}

int run_view(const ViewArgs& args) {
  RunFiles files;
  for (const auto& out : args.outputs) {
    if (!is_image_path(out))
      throw CLI::ValidationError("-o", out.string() + ": use a .exr or .png file name");
    files.output(out, "-o");
  }
  for (const auto& [out, option] : {std::pair{args.fields, "--fields"},
                                    std::pair{args.apparent_mesh, "--apparent-mesh"}}) {
    if (out.empty()) continue;
    if (out.extension() != ".vtp")
      throw CLI::ValidationError(option, out.string() + ": use a .vtp file name");
    files.output(out, option);
  }
  files.input(args.solution, "solution file");
  if (!args.observer.observer_file.empty()) files.input(args.observer.observer_file, "observer file");
  files.prepare_outputs();
  CameraSpec spec = observer_spec(args.observer);
  ShadingOptions shading = shading_options(args.shading);
  // Shares of time at the defaults (640x480, 16 spp, a 10k-patch solution): reading 0.1 s,
  // rendering 1 s, the rest exposure and the files 0.1 s, the apparent mesh about 0.5 s.
  std::vector<ProgressStep> plan{{"reading", 0.1}, {"render", 1.0}, {"writing", 0.1}};
  if (!args.fields.empty()) plan.push_back({"fields", 0.05});
  if (!args.apparent_mesh.empty()) plan.push_back({"apparent mesh", 0.5});
  ProgressBar progress(args.quiet, plan);
  progress.update("reading", 0.0);
  Solution solution = read_solution(args.solution);
  SceneView view(solution);
  check_render_memory(spec, shading);
  Camera camera(spec);

  RenderedImage image = render(view, camera, shading, [&](double f) { progress.update("render", f); });
  progress.update("writing", 0.0);

  ToneSettings tone;
  tone.quantity = *parse_quantity(args.display.quantity);
  tone.curve = *parse_tone_curve(args.display.tone);
  auto metadata = observer_metadata(spec, shading);
  metadata.emplace_back("solution", args.solution.filename().string());
  bool need_exposure = !args.fields.empty() || !args.apparent_mesh.empty();
  for (const auto& out : args.outputs) need_exposure |= out.extension() != ".exr";
  if (need_exposure) tone.exposure = exposure_for(args, view, spec, shading, image, tone.quantity);
  // All outputs or none: each is finished as a temporary before any is renamed into place.
  OutputBatch batch;
  std::vector<std::filesystem::path> written;
  for (const auto& out : args.outputs) {
    write_image(out, image, camera, tone, metadata);
    written.push_back(out);
  }
  // One file at a time, so the bar names what is being made; both at the PNG's colour tone.
  const FieldMetadata field_metadata(metadata.begin(), metadata.end());
  const ToneSettings file_tone = !args.fields.empty() || !args.apparent_mesh.empty()
                                     ? colour_tone(tone, view, spec, shading)
                                     : tone;
  if (!args.fields.empty()) {
    progress.update("fields", 0.0);
    write_observer_files(view, camera, shading, file_tone, args.fields, {}, field_metadata);
    written.push_back(args.fields);
  }
  if (!args.apparent_mesh.empty()) {
    progress.update("apparent mesh", 0.0);
    write_observer_files(view, camera, shading, file_tone, {}, args.apparent_mesh, field_metadata,
                         args.apparent);
    written.push_back(args.apparent_mesh);
  }
  batch.commit();
  progress.done();
  if (!args.quiet)
    for (const auto& file : written) std::cout << "wrote " << file.string() << '\n';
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
  add_apparent_angle_option(app, args->apparent);
  return [args] { return run_view(*args); };
}

}  // namespace relrad
