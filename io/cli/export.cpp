// relrad export SOLUTION.vtp -o DIR/ | scene.glb: the interactive browser viewer (a folder) or the
// lit mesh as glTF 2.0 binary.
#include <filesystem>
#include <iostream>
#include <memory>

#include "io/cli/cli.hpp"
#include "io/cli/observer_options.hpp"
#include "io/formats/gltf/glb_file.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "io/formats/web/web_scene.hpp"
#include "io/formats/web/web_viewer.hpp"
#include "io/guards/atomic_file.hpp"
#include "io/guards/run_files.hpp"

namespace relrad {

namespace {

struct ExportArgs {
  std::filesystem::path solution, output;
  ObserverArgs observer;
  double exposure = 0.0;
  bool quiet = false;
};

/// A folder is asked for by a trailing '/', an existing folder, or a name without extension.
bool wants_folder(const std::filesystem::path& out) {
  std::error_code ec;
  return !out.has_filename() || std::filesystem::is_directory(out, ec) || out.extension().empty();
}

int run_export(const ExportArgs& args) {
  RunFiles files;
  const bool folder = wants_folder(args.output);
  if (!folder && args.output.extension() != ".glb")
    throw CLI::ValidationError("-o", args.output.string() + ": use a folder (DIR/) or a .glb file name");
  if (folder) {
    // Replacing the folder must not remove the input from inside it.
    std::error_code ec;
    const auto dir = std::filesystem::weakly_canonical(args.output, ec);
    const auto in = std::filesystem::weakly_canonical(args.solution, ec);
    if (!dir.empty() && std::mismatch(dir.begin(), dir.end(), in.begin(), in.end()).first == dir.end())
      throw OutputError(args.output.string() + ": holds the input " + args.solution.string() +
                        "; export to another folder");
    check_web_viewer_target(args.output);
    files.input(args.solution, "solution file");
  } else {
    files.output(args.output, "-o");
    files.input(args.solution, "solution file");
    files.prepare_outputs();
  }
  CameraSpec pose = observer_spec(args.observer);
  pose.forward = Camera(pose).forward();  // --look-at resolved into the S' direction
  const Solution solution = read_solution(args.solution);
  if (folder) {
    WebSceneOptions options;
    options.pose = pose;
    options.solution_name = args.solution.filename().string();
    const std::vector<std::uint8_t> container = web_scene_container(solution, options);
    write_web_viewer(args.output, container);
    if (!args.quiet)
      std::cout << "wrote " << args.output.string() << " (open index.html; scene "
                << container.size() / 1024 << " KiB)\n";
  } else {
    GlbOptions options;
    options.exposure = args.exposure;
    options.solution_name = args.solution.filename().string();
    write_glb(args.output, solution, options);
    if (!args.quiet) std::cout << "wrote " << args.output.string() << '\n';
  }
  return exit_ok;
}

}  // namespace

CommandAction add_export_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  app.add_option("solution", args->solution, "Solution file from relrad solve (.vtp)")->required();
  app.add_option("-o,--output", args->output,
                 "DIR/ (static browser viewer: index.html, scripts, scene.js) or FILE.glb (glTF 2.0)")
      ->required();
  add_observer_options(app, args->observer);
  app.add_option("--exposure", args->exposure,
                 "glb: COLOR_0 display value per cd m^-2 (default: automatic from the faces)")
      ->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return [args] { return run_export(*args); };
}

}  // namespace relrad
