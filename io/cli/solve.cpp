// relrad solve SCENE.json -o SOLUTION.vtp: the offline lighting precompute.
#include <filesystem>
#include <map>
#include <string>
#include <iostream>
#include <memory>

#include "io/guards/atomic_file.hpp"
#include "io/cli/cli.hpp"
#include "io/diagnostics.hpp"
#include "io/cli/progress.hpp"
#include "io/guards/heap_reuse.hpp"
#include "io/guards/resource_guard.hpp"
#include "io/guards/run_files.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "radiosity/solver.hpp"

namespace relrad {

namespace {

struct SolveArgs {
  std::filesystem::path scene;
  std::filesystem::path output;
  SolverOptions solver;
  /// The accuracy options given on the command line, by scene-file key: they override the
  /// scene's "solver" settings.
  std::map<std::string, CLI::Option*> accuracy_options;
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
            << "  links " << r.links << " (per element, at it and its clusters: median "
            << r.links_per_element[0] << ", 99th percentile " << r.links_per_element[2]
            << ", largest " << r.links_per_element[3] << "), rays " << r.rays << ", threads "
            << r.threads << ", seed " << r.seed << '\n'
            << "  time: form factors " << r.form_factor_seconds << " s, solve " << r.solve_seconds
            << " s, total " << r.total_seconds << " s; peak memory " << r.peak_memory_mb << " MB\n"
            << "  power: emitted " << r.emitted_w << " W, absorbed " << r.absorbed_w
            << " W (" << r.absorbed_back_w << " W of it on back sides), escaped " << r.escaped_w
            << " W\n"
            << "wrote " << output.string() << '\n';
}

/// The steps of a solve in the order solve_radiosity reports them (radiosity/solver.cpp: each
/// round's link passes, each a "form factors" then a "solve" phase, named "round k: ..." when
/// subdividing; then "reconstruct"), with the meshing before and the writing after. Shares of
/// time, measured on the Cornell box (10k patches: meshing 0.2 s, first-pass links at a 16x
/// coarser threshold 0.15 s, last-pass links 1.2 s, iterations 0.1-0.2 s each): a round with
/// subdivision costs about 1.5x the one before, as the elements grow.
std::vector<ProgressStep> solve_plan(const SolverOptions& o) {
  std::vector<ProgressStep> plan{{"meshing", 0.15}};
  double round_weight = 1.0;
  for (int round = 0; round <= o.refine_rounds; ++round, round_weight *= 1.5) {
    const std::string prefix =
        o.refine_rounds > 0 ? "round " + std::to_string(round + 1) + ": " : "";
    const int passes = round == 0 ? o.refine_passes : 1;
    for (int pass = 0; pass < passes; ++pass) {
      const double share = pass + 1 < passes ? 0.15 : 1.0;  // coarse passes before the last
      plan.push_back({prefix + "form factors", 0.75 * share * round_weight});
      plan.push_back({prefix + "solve", 0.15 * share * round_weight});
    }
  }
  plan.push_back({"reconstruct", 0.02});
  plan.push_back({"writing", 0.05});
  return plan;
}

int run_solve(const SolveArgs& args) {
  keep_freed_heap_memory();
  // Every file known before any work: the scene's meshes and CSVs join as load_scene reads them,
  // before meshing, and are refused as the output there.
  RunFiles files;
  files.output(args.output, "-o");
  files.input(args.scene, "scene file");
  files.prepare_outputs();  // now, not after hours of solving
  Diagnostics diagnostics;
  SceneLimits limits;
  // Before meshing, from the patches the scene asks for (a 10M-patch scene is refused at once,
  // not after minutes of meshing); vertices about 0.6 x patches (closed meshes have half as
  // many, crease splits add some). The link threshold is the command line's: the scene's own
  // "solver" settings are known only once it is read.
  limits.before_meshing = [&args](double patches, int bins) {
    std::vector<MemoryItem> items = meshing_memory(patches);
    for (MemoryItem& item : solve_memory(patches, 0.6 * patches, bins,
                                         expected_links(patches, args.solver.refine_epsilon)))
      items.push_back(std::move(item));
    check_memory("solving " + args.scene.string(), items);
  };
  // The bar starts from the command line's settings; the scene file's "solver" section, read
  // with the scene, replans what follows the meshing.
  ProgressBar progress(args.quiet, solve_plan(args.solver));
  progress.update("meshing", 0.0);
  Scene scene = load_scene(args.scene, diagnostics, limits,
                           [&progress](double f) { progress.update("meshing", f); });
  if (!args.quiet && !diagnostics.all().empty()) {
    progress.pause();
    diagnostics.print(std::cerr);
  }
  SolverOptions options = with_scene_settings(args.solver, scene.solver, [&args](const char* key) {
    const auto it = args.accuracy_options.find(key);
    return it != args.accuracy_options.end() && it->second->count() > 0;
  });
  if (options.refine_rounds != args.solver.refine_rounds ||
      options.refine_passes != args.solver.refine_passes) {
    std::vector<ProgressStep> plan = solve_plan(options);
    progress.replan(std::vector<ProgressStep>(plan.begin() + 1, plan.end()));  // after meshing
  }
  check_memory("solving " + args.scene.string(),
               solve_memory(scene.mesh.face_count(), scene.mesh.vertex_count(), scene.grid.bins(),
                            expected_links(scene.mesh.face_count(), options.refine_epsilon)));
  // Subdivision rounds are checked as they come, with the elements they will have: a bound
  // made up front (4x a round) would refuse solves that fit, as most rounds grow far less.
  const int bins = scene.grid.bins();
  options.before_round = [&args, bins, epsilon = options.refine_epsilon](int elements, int vertices) {
    std::vector<MemoryItem> items =
        solve_memory(elements, vertices, bins, expected_links(elements, epsilon));
    for (MemoryItem& item : items) item.setting = "--refine-rounds or --max-elements (or raise --refine-jump)";
    check_memory("subdivision round of " + args.scene.string() + " (" +
                     std::to_string(elements) + " elements)",
                 items);
  };
  // The up-front estimate assumes links per element (expected_links); a room of furniture may
  // make more. The refinement reports the pairs it holds as it grows, and the guard
  // stops it, before the links are allocated, once they would not fit beside what the process
  // already holds (its resident memory is subtracted from what is available).
  options.check_links = [&args](long long pairs) {  // two links per node pair
    check_memory("solving " + args.scene.string() + " (" + std::to_string(2 * pairs) + " links so far)",
                 {link_memory(2.0 * static_cast<double>(pairs))});
  };
  options.progress = [&progress](const char* phase, double fraction) {
    progress.update(phase, fraction);
  };
  Solution solution = solve_radiosity(std::move(scene), options);
  progress.update("writing", 0.0);
  const SolverReport measured = solution.report;
  solution.report = stored_report(measured, args.record_run);
  write_solution(args.output, solution);
  solution.report = measured;
  progress.done();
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
  auto& given = args->accuracy_options;
  given["link_threshold"] = app.add_option("--link-threshold", args->solver.refine_epsilon,
                 "Link refinement threshold, relative to the scene's mean radiosity: smaller is "
                 "more accurate and makes more links")
      ->check(CLI::Range(link_threshold_range.min, link_threshold_range.max))
      ->capture_default_str();
  given["emitter_link_threshold"] = app.add_option("--emitter-link-threshold",
                 args->solver.emitter_epsilon,
                 "Link threshold of the links that bring an emitter's light (direct light), on "
                 "the scale of --link-threshold; 0, or a value above --link-threshold: "
                 "--link-threshold. A smaller value resolves the shadows of light sources "
                 "without refining all interreflection")
      ->check(CLI::Range(0.0, link_threshold_range.max))
      ->capture_default_str();
  given["refine_rounds"] = app.add_option("--refine-rounds", args->solver.refine_rounds,
                 "Element subdivision rounds: after each, elements whose radiosity jumps to a "
                 "neighbour's, or varies across them, by more than --refine-jump are split in "
                 "four (0 = the meshing's patches are the elements)")
      ->check(CLI::Range(refine_rounds_range.min, refine_rounds_range.max))
      ->capture_default_str();
  given["refine_jump"] = app.add_option("--refine-jump", args->solver.element_epsilon,
                 "Radiosity jump between neighbouring elements (or across one element) that "
                 "splits them, relative to the scene's mean radiosity, times sqrt(the element's "
                 "area / the mean patch area)")
      ->check(CLI::Range(refine_jump_range.min, refine_jump_range.max))
      ->capture_default_str();
  given["split_levels"] = app.add_option("--split-levels", args->solver.split_levels,
                 "Most splits of one element in one round: an element whose jump is more than "
                 "4^(l-1) x --refine-jump is split l times (its children in four again), so a "
                 "sharp shadow on a coarse element is resolved in fewer rounds")
      ->check(CLI::Range(split_levels_range.min, split_levels_range.max))
      ->capture_default_str();
  given["min_element_m"] = app.add_option("--min-element", args->solver.min_element_m,
                 "Elements whose bounding-box diagonal is below this (m) are not split; 0: 0.1% "
                 "of the scene's bounding-box diagonal")
      ->check(CLI::Range(min_element_range_m.min, min_element_range_m.max))
      ->capture_default_str();
  given["max_elements"] = app.add_option("--max-elements", args->solver.max_elements,
                 "No subdivision round that would make more elements than this")
      ->check(CLI::Range(max_elements_range.min, max_elements_range.max))
      ->capture_default_str();
  given["area_weighted_links"] = app.add_option("--area-weighted-links",
                 args->solver.area_weighted_links,
                 "true: a receiver smaller than the meshing's mean patch takes links by "
                 "--link-threshold / sqrt(its area / the mean patch area), as its error weighs "
                 "less in an area-weighted error (a scene of many small parts)")
      ->capture_default_str();
  app.add_flag("-q,--quiet", args->quiet, "No progress bar and no report");
  app.add_flag("--record-run", args->record_run,
               "Also store threads, timings and peak memory in the file (it is then no longer "
               "bitwise reproducible)");
  return [args] { return run_solve(*args); };
}

}  // namespace relrad
