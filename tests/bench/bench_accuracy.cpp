// Benchmark (prints figures, not a test): the accuracy of relrad solves against a path-traced
// reference (tests/scenes/reference/*.csv, format in tests/support/reference_points.hpp), one
// row per setting, with the time and memory each setting costs.
// Usage: bench_accuracy REFERENCE.csv SCENE.json [SETTING...] [--points-out FILE.csv]
//   SETTING: key=value,... (keys: bench_accuracy --help); none: patch_count 1000, 3000, 10000
//   and 30000 at the default solver settings. --points-out (one setting): per-point values.
// Each setting runs in its own process (this program again, with --one SETTING), so that its
// peak memory (the child's ru_maxrss from wait4) is that setting's alone.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "accuracy_setting.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/guards/heap_reuse.hpp"
#include "radiosity/solver.hpp"
#include "reference_points.hpp"
#include "view/scene_view.hpp"

using namespace relrad;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  return s(u.ru_utime) + s(u.ru_stime);
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The child: one setting, measured; prints "ROW\t..." and one "SURF\t..." per reference surface.
int run_one(const std::string& reference_path, const std::string& scene_path,
            const std::string& setting_text, const std::string& points_out) {
  const AccuracySetting setting = parse_setting(setting_text);
  const ReferenceFile reference = read_reference(reference_path);
  const double cpu0 = cpu_seconds(), wall0 = wall_seconds();
  Diagnostics diagnostics;
  Scene scene = setting.meshing ? load_scene(scene_path, diagnostics, *setting.meshing)
                                : load_scene(scene_path, diagnostics);
  const double cpu1 = cpu_seconds();
  check_grid(reference, scene.grid);  // before the solve, not after it
  const SolverOptions options = setting.solver_for(scene.solver);
  const Solution solution = solve_radiosity(std::move(scene), options);
  const double cpu2 = cpu_seconds(), wall2 = wall_seconds();
  const SceneView view(solution);
  const PointValues values = evaluate_at_points(view, reference);
  if (!points_out.empty()) write_point_values(points_out, reference, values);
  const double d = smooth_interior_edge_m;
  const std::vector<SurfaceBias> element = surface_bias(reference, values.element);
  const std::vector<SurfaceBias> shown = surface_bias(reference, values.view);
  const SurfaceBias& worst = worst_surface(element);
  const auto& per = solution.report.links_per_element;
  // The smooth parts: all of them, and the surface where view's error there is largest.
  const double smooth = relative_l2_error(reference, values.view, is_smooth);
  const SurfaceBias* roughest = nullptr;
  for (const SurfaceBias& b : shown)
    if (b.smooth_points > 0 && (!roughest || b.smooth_error > roughest->smooth_error)) roughest = &b;
  std::printf("ROW\t%d\t%lld\t%.4f\t%.4f\t%.4f\t%.4f\t%s\t%.4f\t%.2f\t%.2f\t%.2f\t%d\t%d\t%d\t"
              "%lld/%lld/%lld/%lld\t%.4f\t%s %.4f\n",
              solution.scene.mesh.face_count(), solution.report.links,
              relative_l2_error(reference, values.element),
              relative_l2_error(reference, values.view),
              relative_l2_error(reference, values.element, d),
              relative_l2_error(reference, values.view, d), worst.surface.c_str(), worst.ratio(),
              cpu2 - cpu1, cpu1 - cpu0, wall2 - wall0, values.longer_ray, values.nearest_face,
              values.other_surface, per[0], per[1], per[2], per[3], smooth,
              roughest ? roughest->surface.c_str() : "-", roughest ? roughest->smooth_error : std::nan(""));
  for (std::size_t i = 0; i < element.size(); ++i)
    std::printf("SURF\t%s\t%d\t%.6g\t%.4f\t%.4f\t%d\t%.4f\n", element[i].surface.c_str(),
                element[i].points, element[i].reference_w_m2, element[i].ratio(), shown[i].ratio(),
                shown[i].smooth_points, shown[i].smooth_error);
  return 0;
}

struct ChildResult {
  std::string out;
  int status = 0;
  double peak_mb = 0.0;
};

// Run this program again with --one SETTING; its stdout, exit status and peak memory.
ChildResult run_child(const std::vector<std::string>& args) {
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(fd[1], STDOUT_FILENO);
    close(fd[0]);
    close(fd[1]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    std::perror("execv /proc/self/exe");
    _exit(127);
  }
  close(fd[1]);
  ChildResult r;
  char buffer[4096];
  for (ssize_t n; (n = read(fd[0], buffer, sizeof buffer)) > 0;) r.out.append(buffer, n);
  close(fd[0]);
  rusage usage{};
  wait4(pid, &r.status, 0, &usage);
  r.peak_mb = usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
  return r;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream in(line);
  for (std::string x; std::getline(in, x, '\t');) f.push_back(x);
  return f;
}

void print_header(const ReferenceFile& r, const std::string& scene) {
  char noise[32] = "not stated";
  if (!std::isnan(r.noise_rel_l2)) std::snprintf(noise, sizeof noise, "%g", r.noise_rel_l2);
  std::printf("reference: %s (%zu points, %d bins on %.1f-%.1f nm; %s)\nscene: %s\n",
              r.file.c_str(), r.points.size(), r.bins(), r.bin_edges_nm.front(),
              r.bin_edges_nm.back(), r.comments.empty() ? "" : r.comments[0].c_str(), scene.c_str());
  for (const std::string& c : r.comments) std::printf("  # %s\n", c.c_str());
  std::printf(
      "reference noise (relative L2, noise_rel_l2): %s. An error e below is about\n"
      "sqrt(e_solver^2 + noise^2), so errors near the noise say little.\n"
      "Columns:\n"
      "  faces      patch-mesh faces (the elements)       links   solver links\n"
      "  e_elem     relative area-weighted L2 error of the element values (Solution::reflected\n"
      "             of the face under each point): sqrt(sum_k w_k sum_b dl_b (S-R)^2 /\n"
      "             sum_k w_k sum_b dl_b R^2), w_k = weight_m2, dl_b = bin width (nm)\n"
      "  e_view     the same for what relrad view shows (vertex reconstruction, barycentric)\n"
      "  i_elem, i_view  the same over the interior (edge_m >= %.2f m)\n"
      "  s_view     e_view over the smooth parts: interior points as far from every other\n"
      "             surface (clear_m), fully lit or in full shadow (lit 1 or 0); \"nan\" when\n"
      "             the reference has no lit and clear_m columns\n"
      "  roughest   the surface with the largest e_view over its smooth parts, and that error\n"
      "  worst      the surface whose area-weighted mean of sum_b dl_b B_b (W m^-2), element\n"
      "             values, is farthest from the reference's: solver / reference\n"
      "  solve_cpu  user+sys CPU s of solve_radiosity alone (all threads, getrusage delta)\n"
      "  mesh_cpu   user+sys CPU s of reading and meshing the scene\n"
      "  wall       wall-clock s of reading + meshing + solve\n"
      "  peak_MB    the setting's process peak resident memory (ru_maxrss), MB\n"
      "  found      points located by the longer ray / nearest face (of which the rays hit\n"
      "             another surface); 0/0/0 = every point by the 2e-5 m ray\n"
      "  links/el   links an element gathers over (at it and its clusters): median / 90th /\n"
      "             99th percentile / largest\n"
      "  setting    the setting (key=value; bench_accuracy --help lists the keys)\n",
      noise, smooth_interior_edge_m);
  std::printf("%7s %9s %7s %7s %7s %7s %7s %-26s %-26s %9s %8s %7s %8s %-8s %-22s %s\n", "faces",
              "links", "e_elem", "e_view", "i_elem", "i_view", "s_view", "worst", "roughest",
              "solve_cpu", "mesh_cpu", "wall", "peak_MB", "found", "links/el", "setting");
}

// Run every setting in its own process; print its row, then the per-surface ratios.
int run_all(const std::string& reference_path, const std::string& scene_path,
            const std::vector<std::string>& settings, const std::string& points_out) {
  for (const std::string& s : settings) parse_setting(s);  // refuse a bad one before any runs
  const ReferenceFile reference = read_reference(reference_path);
  print_header(reference, scene_path);
  int failed = 0;
  std::vector<std::vector<std::string>> surfaces;  // per setting: its SURF lines
  for (const std::string& s : settings) {
    std::vector<std::string> args = {"bench_accuracy", "--one", s, reference_path, scene_path};
    if (!points_out.empty()) args.insert(args.end(), {"--points-out", points_out});
    const ChildResult child = run_child(args);
    std::vector<std::string> row, surf;
    std::istringstream lines(child.out);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("ROW\t", 0) == 0) row = fields(line);
      if (line.rfind("SURF\t", 0) == 0) surf.push_back(line);
    }
    surfaces.push_back(surf);
    if (!WIFEXITED(child.status) || WEXITSTATUS(child.status) != 0 || row.size() != 18) {
      std::printf("setting \"%s\" failed (%s %d; its error is above)\n", s.c_str(),
                  WIFEXITED(child.status) ? "exit code" : "signal",
                  WIFEXITED(child.status) ? WEXITSTATUS(child.status) : WTERMSIG(child.status));
      ++failed;
      continue;
    }
    const std::string worst = row[7] + " " + row[8];
    const std::string found = row[12] + "/" + row[13] + "/" + row[14];
    std::printf("%7s %9s %7s %7s %7s %7s %7s %-26s %-26s %9s %8s %7s %8.1f %-8s %-22s %s\n",
                row[1].c_str(), row[2].c_str(), row[3].c_str(), row[4].c_str(), row[5].c_str(),
                row[6].c_str(), row[16].c_str(), worst.c_str(), row[17].c_str(), row[9].c_str(),
                row[10].c_str(), row[11].c_str(), child.peak_mb, found.c_str(), row[15].c_str(),
                s.empty() ? "(scene's meshing, default solver)" : s.c_str());
    std::fflush(stdout);
  }
  std::printf("\nper surface, solver / reference area-weighted mean of sum_b dl_b B_b, "
              "element values (view values), one column per setting in order:\n");
  for (std::size_t i = 0; !surfaces.empty() && i < surfaces[0].size(); ++i) {
    const std::vector<std::string> first = fields(surfaces[0][i]);
    std::printf("  %-22s %5s pts, ref %9.4g W/m^2:", first[1].c_str(), first[2].c_str(),
                std::atof(first[3].c_str()));
    for (const auto& per_setting : surfaces)
      if (i < per_setting.size()) {
        const std::vector<std::string> f = fields(per_setting[i]);
        std::printf("  %s (%s)", f[4].c_str(), f[5].c_str());
      }
    std::printf("\n");
  }
  std::printf("\nper surface, e_view over its smooth parts (points), one column per setting:\n");
  for (std::size_t i = 0; !surfaces.empty() && i < surfaces[0].size(); ++i) {
    std::printf("  %-22s", fields(surfaces[0][i])[1].c_str());
    for (const auto& per_setting : surfaces)
      if (i < per_setting.size()) {
        const std::vector<std::string> f = fields(per_setting[i]);
        std::printf("  %s (%s)", f[7].c_str(), f[6].c_str());
      }
    std::printf("\n");
  }
  return failed ? 1 : 0;
}

int usage(int code) {
  std::fprintf(code ? stderr : stdout,
               "usage: bench_accuracy REFERENCE.csv SCENE.json [SETTING...] "
               "[--points-out FILE.csv]\n  SETTING = key=value,key=value,... with keys:\n%s"
               "  no SETTING: patch_count=1000, 3000, 10000, 30000 at the default solver.\n"
               "  --points-out (exactly one SETTING): per point, the reference and both solver "
               "values (bin sums, W m^-2).\n",
               setting_keys_help().c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  relrad::keep_freed_heap_memory();  // as `relrad solve` does: the times are its times
  std::vector<std::string> positional;
  std::string one, points_out;
  bool child = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return usage(0);
    if ((a == "--one" || a == "--points-out") && i + 1 >= argc) return usage(2);
    if (a == "--one") child = true, one = argv[++i];
    else if (a == "--points-out") points_out = argv[++i];
    else positional.push_back(a);
  }
  if (positional.size() < 2) return usage(2);
  std::vector<std::string> settings(positional.begin() + 2, positional.end());
  if (settings.empty())
    for (int n : {1000, 3000, 10000, 30000}) settings.push_back("patch_count=" + std::to_string(n));
  if (!points_out.empty() && settings.size() != 1 && !child) return usage(2);
  try {
    return child ? run_one(positional[0], positional[1], one, points_out)
                 : run_all(positional[0], positional[1], settings, points_out);
  } catch (const InputError& e) {
    e.diagnostics().print(std::cerr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
  }
  return 1;
}
