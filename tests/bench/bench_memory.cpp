// The memory guard's estimates (io/guards/resource_guard) against the measured peak of relrad
// runs: solve (Cornell box at several patch and bin counts), view (sizes, spectral channels)
// and fly. Each run is a child process; its peak is getrusage(RUSAGE_CHILDREN)'s ru_maxrss via
// wait4. The estimate is what the guard adds to the process's baseline, the baseline being the
// peak of a solve of a 12-patch scene. Prints estimate, peak, ratio and the links per element;
// a solve has two estimates: up front (expected_links, before any link exists) and with the
// links it made (what the guard checks while the refinement holds them).
// The 10k x 4096 solve needs about 2.3 GB and a few minutes; then the classroom example at two
// link thresholds (the room of issue 12's memory target).
// Run by hand: bench_memory [path/to/relrad] (default: the build's relrad next to this program).
#include <cmath>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/guards/resource_guard.hpp"
#include "tests/support/cornell_variant.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
  double peak_mb = 0.0;
  std::string output;
};

/// Runs relrad with arguments (through sh, output captured); peak resident memory in MB.
Run run(const std::string& relrad, const std::string& arguments, const fs::path& log) {
  const std::string command = relrad + " " + arguments + " > " + log.string() + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {usage.ru_maxrss / 1024.0, text.str()};
}

double total_mb(const std::vector<relrad::MemoryItem>& items) {
  double bytes = 0.0;
  for (const auto& item : items) bytes += item.bytes;
  return bytes / (1024.0 * 1024.0);
}

/// A copy of the Cornell box at patch_count patches and `bins` bins, its files named absolutely.
fs::path cornell(const fs::path& dir, int patches, int bins) {
  std::string s = relrad::bench::cornell_variant_text(patches, bins);
  std::string absolute = "\"file\": \"";
  absolute += relrad::bench::cornell_dir();
  s = std::regex_replace(s, std::regex("\"file\": \""), absolute);
  const fs::path out = dir / ("cornell_" + std::to_string(patches) + "_" + std::to_string(bins) + ".json");
  std::ofstream(out) << s;
  return out;
}

double number_after(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  return at == std::string::npos ? 0.0 : std::atof(text.c_str() + at + key.size());
}

void print(const char* what, double estimate_mb, double baseline_mb, double peak_mb) {
  const double total = estimate_mb + baseline_mb;
  std::printf("%-44s estimate %7.1f MB (+ baseline %5.1f = %7.1f)  peak %7.1f MB  ratio %.2f\n",
              what, estimate_mb, baseline_mb, total, peak_mb, total / peak_mb);
}

/// A solve's two estimates against its peak: up front (expected_links, before meshing: what
/// refuses a hopeless run at once) and with the links the solve made (what the guard checks
/// as the refinement holds them). After subdivision rounds (rounded: true) the meshing is long
/// over, and the guard that checks a round counts the solve's items alone.
void print_solve(const char* what, double elements, double bins, double links,
                 double up_front_links, double baseline_mb, double peak_mb, bool rounded = false) {
  auto estimate = [&](double l) {
    auto items = rounded ? std::vector<relrad::MemoryItem>{} : relrad::meshing_memory(elements);
    for (auto& item : relrad::solve_memory(elements, 0.6 * elements, bins, l)) items.push_back(item);
    return total_mb(items) + baseline_mb;
  };
  const double before = estimate(up_front_links), after = estimate(links);
  std::printf("%-44s peak %7.1f MB  up front %7.1f MB (ratio %.2f)  with its %.2f M links %7.1f MB "
              "(ratio %.2f)\n",
              what, peak_mb, before, before / peak_mb, links / 1e6, after, after / peak_mb);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string relrad =
      argc > 1 ? argv[1] : (fs::path(argv[0]).parent_path().parent_path() / "relrad").string();
  const fs::path dir = fs::temp_directory_path() / ("relrad_bench_memory_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const double baseline = run(relrad, "solve -q " + cornell(dir, 12, 8).string() + " -o " +
                                          (dir / "tiny.vtp").string(), dir / "log").peak_mb;
  std::printf("baseline (a 12-patch solve): %.1f MB\n", baseline);
  const double eps = 0.005;  // the default --link-threshold
  fs::path solution;
  for (const auto& [patches, bins] : std::vector<std::pair<int, int>>{
           {1000, 64}, {1000, 1024}, {1000, 4096}, {4000, 64}, {4000, 1024}, {10000, 4096}}) {
    const fs::path scene = cornell(dir, patches, bins);
    const fs::path out = dir / (scene.stem().string() + ".vtp");
    const Run r = run(relrad, "solve " + scene.string() + " -o " + out.string(), dir / "log");
    const double elements = number_after(r.output, "solved ");
    const double links = number_after(r.output, "links ");
    char what[96];
    std::snprintf(what, sizeof what, "solve %d patches x %d bins (%.0f links/el.)", patches, bins,
                  links / elements);
    print_solve(what, elements, bins, links, relrad::expected_links(patches, eps), baseline, r.peak_mb);
    if (patches == 1000 && bins == 64) solution = out;
  }
  // The room: the classroom example (its scene file's patch_count, 32 bins) at two link thresholds,
  // and with a subdivision round of up to three splits (the guard checks it with the elements
  // it makes; "up front" is then the meshing's patches only); the last row is the example's own
  // settings, with the emitters' links at their own threshold (which the up-front estimate
  // does not know of) and area-weighted links. Every row gives every accuracy option, so that
  // none comes from the scene's "solver" section.
  const std::string room = std::string(RELRAD_SOURCE_DIR) + "/examples/classroom/classroom.json";
  std::ifstream room_file(room);
  // The up-front estimate's patches: the scene file's own meshing.patch_count (// comments).
  const int room_patches = nlohmann::json::parse(room_file, nullptr, true, true)
                               .at("meshing").at("patch_count").get<int>();
  struct RoomRow {
    double threshold, emitter_threshold;
    bool area_links;
    double jump;  // the subdivision round's refine_jump; 0: no round
  };
  for (const RoomRow& row : std::vector<RoomRow>{{0.005, 0.0, false, 0.0},
                                                 {0.02, 0.0, false, 0.0},
                                                 {0.02, 0.0, false, 0.2},
                                                 {0.03, 0.009, true, 0.15}}) {
    const bool subdivided = row.jump > 0.0;
    std::string arguments = "solve " + room;
    arguments += " --link-threshold " + std::to_string(row.threshold);
    arguments += " --emitter-link-threshold " + std::to_string(row.emitter_threshold);
    arguments += subdivided ? " --refine-rounds 1 --refine-jump " + std::to_string(row.jump) +
                                  " --split-levels 3"
                            : " --refine-rounds 0";
    arguments += row.area_links ? " --area-weighted-links true" : " --area-weighted-links false";
    arguments += " -o " + (dir / "room.vtp").string();
    const Run r = run(relrad, arguments, dir / "log");
    const double elements = number_after(r.output, "solved ");
    const double links = number_after(r.output, "links ");
    char emitters[48] = "";
    if (row.emitter_threshold > 0.0)
      std::snprintf(emitters, sizeof emitters, ", emitters %g", row.emitter_threshold);
    char what[128];
    char round[48] = "";
    if (subdivided) std::snprintf(round, sizeof round, ", 1 round of 3 splits at jump %g", row.jump);
    std::snprintf(what, sizeof what, "solve classroom, link threshold %g%s%s%s (%.0f links/el.)",
                  row.threshold, emitters, round, row.area_links ? ", area-weighted" : "",
                  links / elements);
    print_solve(what, elements, 32, links, relrad::expected_links(room_patches, row.threshold),
                baseline, r.peak_mb, subdivided);
  }
  std::string wavelengths = "400";
  for (int nm = 405; nm <= 715; nm += 5) {
    wavelengths += ',';  // not "," + to_string: GCC 12's -Wrestrict false positive
    wavelengths += std::to_string(nm);
  }
  for (const auto& [side, channels] : std::vector<std::pair<int, int>>{{512, 0}, {1024, 0}, {1024, 64}}) {
    const std::string spectral = channels > 0 ? " --wavelengths " + wavelengths : "";
    const Run r = run(relrad, "view -q " + solution.string() + " --size " + std::to_string(side) +
                                  "x" + std::to_string(side) + spectral + " -o " +
                                  (dir / "v.exr").string(), dir / "log");
    char what[96];
    std::snprintf(what, sizeof what, "view %dx%d, %d spectral channels", side, side, channels);
    print(what, total_mb(relrad::image_memory(side, side, channels)), baseline, r.peak_mb);
  }
  const fs::path path = dir / "path.json";
  std::ofstream(path) << R"({"format_version": 1, "worldline": {"type": "uniform",
    "start_m": [0.278, 0.273, -0.8], "beta": [0, 0, 0.5]}, "frames": {"count": 3, "duration_s": 1e-9}})";
  const Run r = run(relrad, "fly -q " + solution.string() + " " + path.string() + " -o " +
                                (dir / "fly").string() + " --size 1024x1024 --exr",
                    dir / "log");
  // fly renders one frame per thread at once (as the guard counts them).
  const int at_once = std::min(3, static_cast<int>(std::thread::hardware_concurrency()));
  print("fly 3 frames 1024x1024 (PNG + EXR)",
        at_once * total_mb(relrad::image_memory(1024, 1024, 0, false)) +
            total_mb(relrad::image_memory(0, 0, 0, true)),
        baseline, r.peak_mb);
  fs::remove_all(dir);
  return 0;
}
