// relrad solve SCENE.json -o SOLUTION.vtp: the offline lighting precompute.
#include <filesystem>
#include <iostream>
#include <memory>

#include "io/guards/atomic_file.hpp"
#include "io/cli/cli.hpp"
#include "io/diagnostics.hpp"
#include "io/cli/progress.hpp"
#include "io/guards/resource_guard.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "radiosity/solver.hpp"

namespace relrad {

namespace {

struct SolveArgs {
  std::filesystem::path scene;
  std::filesystem::path output;
  SolverOptions solver;
  bool quiet = false;
  bool record_run = false;
};

/// Without --record-run the file keeps only what the inputs determine: the thread count, the
/// timings and the peak memory differ between runs, so they are printed but stored as 0, and
/// the same scene, options and seed give a bitwise-identical file on any machine.
SolverReport stored_report(SolverReport report, bool record_run) {
  if (record_run) return report;
  report.threads = 0;
  report.form_factor_seconds = report.visibility_seconds = report.solve_seconds = 0.0;
  report.total_seconds = 0.0;
  report.peak_memory_mb = 0.0;
  return report;
}

void print_report(const Solution& solution, const std::filesystem::path& output) {
  const SolverReport& r = solution.report;
  std::cout << "solved " << solution.scene.mesh.face_count() << " elements x "
            << solution.scene.grid.bins() << " bins (" << r.method << ")\n";
  if (r.refine_rounds > 0)
    std::cout << "  " << r.refine_rounds << " subdivision rounds\n";
  std::cout
            << "  stop: " << r.stop_reason << " after " << r.iterations << " iterations, residual "
            << r.residual << " (tolerance " << r.tolerance << ")\n"
            << "  links " << r.links << ", rays " << r.rays << ", threads " << r.threads
            << ", seed " << r.seed << '\n'
            << "  time: form factors " << r.form_factor_seconds << " s, solve " << r.solve_seconds
            << " s, total " << r.total_seconds << " s; peak memory " << r.peak_memory_mb << " MB\n"
            << "  power: emitted " << r.emitted_w << " W, absorbed " << r.absorbed_w
            << " W (" << r.absorbed_back_w << " W of it on back sides), escaped " << r.escaped_w
            << " W\n"
            << "wrote " << output.string() << '\n';
}

int run_solve(const SolveArgs& args) {
  std::filesystem::path inputs[] = {args.scene};
  check_output_path(args.output, inputs);
  check_output_writable(args.output);  // now, not after hours of solving
  Diagnostics diagnostics;
  SceneLimits limits;
  // Before meshing, from the patches the scene asks for (a 10M-patch scene is refused at once,
  // not after minutes of meshing); vertices about 0.6 x patches (closed meshes have half as
  // many, crease splits add some).
  limits.before_meshing = [&args](double patches, int bins) {
    std::vector<MemoryItem> items = meshing_memory(patches);
    for (MemoryItem& item : solve_memory(patches, 0.6 * patches, bins, args.solver.refine_epsilon))
      items.push_back(std::move(item));
    check_memory("solving " + args.scene.string(), items);
  };
  Scene scene = load_scene(args.scene, diagnostics, limits);
  if (!args.quiet) diagnostics.print(std::cerr);
  check_memory("solving " + args.scene.string(),
               solve_memory(scene.mesh.face_count(), scene.mesh.vertex_count(), scene.grid.bins(),
                            args.solver.refine_epsilon));

  ProgressBar progress(args.quiet);
  SolverOptions options = args.solver;
  // Subdivision rounds are checked as they come, with the elements they will have: a bound
  // made up front (4x a round) would refuse solves that fit, as most rounds grow far less.
  const int bins = scene.grid.bins();
  options.before_round = [&args, bins](int elements, int vertices) {
    std::vector<MemoryItem> items = solve_memory(elements, vertices, bins,
                                                 args.solver.refine_epsilon);
    for (MemoryItem& item : items) item.setting = "--refine-rounds or --max-elements (or raise --refine-jump)";
    check_memory("subdivision round of " + args.scene.string() + " (" +
                     std::to_string(elements) + " elements)",
                 items);
  };
  options.progress = [&progress](const char* phase, double fraction) {
    progress.update(phase, fraction);
  };
  Solution solution = solve_radiosity(std::move(scene), options);
  progress.done();
  const SolverReport measured = solution.report;
  solution.report = stored_report(measured, args.record_run);
  write_solution(args.output, solution);
  solution.report = measured;
  if (!args.quiet) print_report(solution, args.output);
  return exit_ok;
}

}  // namespace

CommandAction add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  // No CLI::ExistingFile: a missing scene is a bad input (exit 1, as for `check`), not a usage error.
  app.add_option("scene", args->scene, "Scene description (JSON)")->required();
  app.add_option("-o,--output", args->output, "Solution file to write (.vtp)")->required();
  app.add_option("--threads", args->solver.threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--seed", args->solver.seed, "Seed of the visibility sampling");
  app.add_option("--tolerance", args->solver.tolerance,
                 "Stop when the residual falls below this fraction of the emitted power")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-iterations", args->solver.max_iterations, "Iteration cap")
      ->check(CLI::Range(1, 100000));
  app.add_option("--link-threshold", args->solver.refine_epsilon,
                 "Link refinement threshold, relative to the scene's mean radiosity: smaller is "
                 "more accurate and makes more links")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  app.add_option("--refine-rounds", args->solver.refine_rounds,
                 "Element subdivision rounds: after each, elements whose radiosity jumps to a "
                 "neighbour's by more than --refine-jump are split in four (0 = the meshing's "
                 "patches are the elements)")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  app.add_option("--refine-jump", args->solver.element_epsilon,
                 "Radiosity jump between neighbouring elements that splits them, relative to the "
                 "scene's mean radiosity")
      ->check(CLI::Range(1e-4, 10.0))
      ->capture_default_str();
  app.add_option("--min-element", args->solver.min_element_m,
                 "Elements whose bounding-box diagonal is below this (m) are not split; 0: 0.1% "
                 "of the scene's bounding-box diagonal")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--max-elements", args->solver.max_elements,
                 "No subdivision round that would make more elements than this")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  app.add_flag("-q,--quiet", args->quiet, "No progress bar and no report");
  app.add_flag("--record-run", args->record_run,
               "Also store threads, timings and peak memory in the file (it is then no longer "
               "bitwise reproducible)");
  return [args] { return run_solve(*args); };
}

}  // namespace relrad
