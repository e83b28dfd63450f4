// relrad solve SCENE.json -o SOLUTION.vtp: the offline lighting precompute.
#include <filesystem>
#include <iostream>
#include <memory>

#include "io/atomic_file.hpp"
#include "io/cli.hpp"
#include "io/diagnostics.hpp"
#include "io/progress.hpp"
#include "io/scene_reader.hpp"
#include "io/solution_file.hpp"
#include "radiosity/solver.hpp"

namespace relrad {

namespace {

struct SolveArgs {
  std::filesystem::path scene;
  std::filesystem::path output;
  SolverOptions solver;
  bool quiet = false;
};

void print_report(const Solution& solution, const std::filesystem::path& output) {
  const SolverReport& r = solution.report;
  std::cout << "solved " << solution.scene.mesh.face_count() << " patches x "
            << solution.scene.grid.bins() << " bins (" << r.method << ")\n"
            << "  stop: " << r.stop_reason << " after " << r.iterations << " iterations, residual "
            << r.residual << " (tolerance " << r.tolerance << ")\n"
            << "  links " << r.links << ", rays " << r.rays << ", threads " << r.threads
            << ", seed " << r.seed << '\n'
            << "  time: form factors " << r.form_factor_seconds << " s, solve " << r.solve_seconds
            << " s, total " << r.total_seconds << " s; peak memory " << r.peak_memory_mb << " MB\n"
            << "  power: emitted " << r.emitted_w << " W, absorbed " << r.absorbed_w
            << " W, escaped " << r.escaped_w << " W\n"
            << "wrote " << output.string() << '\n';
}

int run_solve(const SolveArgs& args) {
  std::filesystem::path inputs[] = {args.scene};
  check_output_path(args.output, inputs);
  Diagnostics diagnostics;
  Scene scene = load_scene(args.scene, diagnostics);
  if (!args.quiet) diagnostics.print(std::cerr);

  ProgressBar progress(args.quiet);
  SolverOptions options = args.solver;
  options.progress = [&progress](const char* phase, double fraction) {
    progress.update(phase, fraction);
  };
  Solution solution = solve_radiosity(std::move(scene), options);
  progress.done();
  write_solution(args.output, solution);
  if (!args.quiet) print_report(solution, args.output);
  return exit_ok;
}

}  // namespace

CommandAction add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  app.add_option("scene", args->scene, "Scene description (JSON)")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", args->output, "Solution file to write (.vtp)")->required();
  app.add_option("--threads", args->solver.threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--seed", args->solver.seed, "Seed of the visibility sampling");
  app.add_option("--tolerance", args->solver.tolerance,
                 "Stop when the residual falls below this fraction of the emitted power")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-iterations", args->solver.max_iterations, "Iteration cap")
      ->check(CLI::Range(1, 100000));
  app.add_flag("-q,--quiet", args->quiet, "No progress bar and no report");
  return [args] { return run_solve(*args); };
}

}  // namespace relrad
