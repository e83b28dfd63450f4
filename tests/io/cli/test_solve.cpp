// relrad solve's accuracy options as a user runs them: link threshold and element subdivision.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "io/formats/solution/solution_file.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

using robust::run_relrad;
using robust::write_bytes;
namespace fs = std::filesystem;

// A box with a small lamp under its ceiling and a block on its floor: shadows for the element
// criterion to find.
constexpr const char* box_scene = R"({"format_version": 1, "wavelengths": {"bins": 4},
  "meshing": {"patch_count": 400},
  "materials": {"wall": {"reflectance": 0.6}, "lamp": {"reflectance": 0, "emission": 5}},
  "shapes": [{"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "inward": true, "material": "wall"},
             {"type": "box", "min": [0.3, 0, 0.3], "max": [0.6, 0.4, 0.6], "material": "wall"},
             {"type": "rectangle", "corner": [0.4, 0.99, 0.4], "u": [0, 0, 0.2], "v": [0.2, 0, 0],
              "material": "lamp"}]})";

fs::path folder(const char* name) {
  const fs::path dir = fs::temp_directory_path() / ("relrad_solve_cli_" + std::string(name) + "_" +
                                                    std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(SolveCli, SubdivisionSplitsElementsAndRecordsTheirPatches) {
  const fs::path dir = folder("refine");
  write_bytes(dir / "box.json", box_scene);
  const auto plain = run_relrad("solve -q " + (dir / "box.json").string() + " -o " +
                                (dir / "plain.vtp").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  const auto refined = run_relrad("solve " + (dir / "box.json").string() + " -o " +
                                  (dir / "refined.vtp").string() +
                                  " --refine-rounds 2 --refine-jump 0.05 --min-element 0.02");
  ASSERT_EQ(refined.exit_code, 0) << refined.output;
  EXPECT_NE(refined.output.find("subdivision rounds"), std::string::npos) << refined.output;
  const Solution a = read_solution(dir / "plain.vtp"), b = read_solution(dir / "refined.vtp");
  EXPECT_GT(b.scene.mesh.face_count(), a.scene.mesh.face_count());
  EXPECT_NEAR(b.scene.mesh.total_area(), a.scene.mesh.total_area(), 1e-9);
  int split = 0;
  for (int f = 0; f < b.scene.mesh.face_count(); ++f) {
    ASSERT_GE(b.scene.mesh.patch(f), 0);
    ASSERT_LT(b.scene.mesh.patch(f), a.scene.mesh.face_count());
    split += b.scene.mesh.patch(f) != f;
  }
  EXPECT_GT(split, 0);
  fs::remove_all(dir);
}

// `relrad solve -q dir/scene -o dir/out extra`, which must succeed; the solution it wrote.
Solution solve_in(const fs::path& dir, const std::string& scene, const std::string& out,
                  const std::string& extra) {
  const auto r = run_relrad("solve -q " + (dir / scene).string() + " -o " + (dir / out).string() + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_solution(dir / out);
}

// The scene file's "solver" section sets the accuracy; an option given on the command line
// overrides the same setting and leaves the others.
TEST(SolveCli, SceneSolverSettingsApplyUnlessTheCommandLineOverrides) {
  const fs::path dir = folder("scene_settings");
  std::string scene = box_scene;
  scene.replace(scene.find(R"("meshing")"), 0,
                R"("solver": {"refine_rounds": 2, "refine_jump": 0.05, "split_levels": 2, "min_element_m": 0.02}, )");
  write_bytes(dir / "box.json", scene);
  write_bytes(dir / "plain.json", box_scene);
  auto solve = [&](const std::string& scene_name, const std::string& out, const std::string& extra) {
    return solve_in(dir, scene_name, out, extra).scene.mesh.face_count();
  };
  const int plain = solve("plain.json", "plain.vtp", "");
  const int from_scene = solve("box.json", "scene.vtp", "");
  const std::string rounds = " --refine-rounds 2 --refine-jump 0.05 --min-element 0.02";
  const int from_options = solve("plain.json", "options.vtp", rounds + " --split-levels 2");
  const int one_split = solve("plain.json", "one_split.vtp", rounds);
  EXPECT_GT(from_scene, plain);
  EXPECT_EQ(from_scene, from_options) << "the scene's settings are the options' settings";
  EXPECT_GT(from_scene, one_split) << "two splits a round where the jump asks for them";
  EXPECT_EQ(solve("box.json", "overridden.vtp", " --refine-rounds 0"), plain);
  EXPECT_EQ(solve("box.json", "one_level.vtp", " --split-levels 1"), one_split);
  fs::remove_all(dir);
}

// The links of one scene file solved with its "solver" section `with` (which holds the setting
// under test) and with `without` (the same section without it), and of each with a command-line
// option: `same` given to the plain file, `off` given to the file with the setting.
struct SettingLinks {
  long long plain, from_scene, from_option, overridden;
};
SettingLinks links_with_setting(const char* name, const std::string& base, const std::string& with,
                                const std::string& without, const std::string& same,
                                const std::string& off) {
  const fs::path dir = folder(name);
  std::string scene = base, plain_scene = base;
  scene.replace(scene.find(R"("meshing")"), 0, R"("solver": {)" + with + "}, ");
  plain_scene.replace(plain_scene.find(R"("meshing")"), 0, R"("solver": {)" + without + "}, ");
  write_bytes(dir / "box.json", scene);
  write_bytes(dir / "plain.json", plain_scene);
  auto links = [&](const std::string& scene_name, const std::string& out, const std::string& extra) {
    return solve_in(dir, scene_name, out, extra).report.links;
  };
  const SettingLinks result{links("plain.json", "plain.vtp", ""), links("box.json", "scene.vtp", ""),
                            links("plain.json", "option.vtp", " " + same),
                            links("box.json", "overridden.vtp", " " + off)};
  fs::remove_all(dir);
  return result;
}

// The emitter threshold from the scene file or the command line: the lamp's links get finer
// (more links), the option overrides the file's value, and the same value gives the same links.
TEST(SolveCli, EmitterLinkThresholdFromTheSceneOrTheCommandLine) {
  // A lamp panel of 0.8 m x 0.8 m: dim enough per m^2 that the threshold 0.1 links it to
  // clusters (the small lamp's links are between elements at any threshold).
  std::string panel = box_scene;
  panel.replace(panel.find("[0.4, 0.99, 0.4]"), 16, "[0.1, 0.99, 0.1]");
  panel.replace(panel.find("[0, 0, 0.2]"), 11, "[0, 0, 0.8]");
  panel.replace(panel.find("[0.2, 0, 0]"), 11, "[0.8, 0, 0]");
  const SettingLinks l = links_with_setting(
      "emitter_threshold", panel, R"("link_threshold": 0.1, "emitter_link_threshold": 0.005)",
      R"("link_threshold": 0.1)", "--emitter-link-threshold 0.005", "--emitter-link-threshold 0");
  EXPECT_GT(l.from_scene, l.plain);
  EXPECT_EQ(l.from_option, l.from_scene);
  EXPECT_EQ(l.overridden, l.plain);
}

// Area-weighted links from the scene file or the command line: after a subdivision round most
// elements are below the meshing's mean patch area, so their links are coarser (fewer links);
// the option overrides the file's value both ways, and the same value gives the same links.
TEST(SolveCli, AreaWeightedLinksFromTheSceneOrTheCommandLine) {
  const std::string rounds = R"("refine_rounds": 1, "split_levels": 2)";
  const SettingLinks l = links_with_setting(
      "area_links", box_scene, rounds + R"(, "area_weighted_links": true)", rounds,
      "--area-weighted-links true", "--area-weighted-links false");
  EXPECT_LT(l.from_scene, l.plain);
  EXPECT_EQ(l.from_option, l.from_scene);
  EXPECT_EQ(l.overridden, l.plain);
}

TEST(SolveCli, SubdivisionRoundsAreCheckedAgainstTheMemoryLimit) {
  // The cap counts the process's resident baseline (~150-165 MB of libraries and the scene):
  // 200 MB leaves 35-50 MB. 400 patches fit (links about 4 MB), and so does the first round
  // (about 1,600 elements, 16 MB); splitting nearly every element again makes about 6,600 by the
  // second round, whose links (about 66 MB) do not: the solve stops there, with an error naming
  // the round and the settings, and writes nothing.
  const fs::path dir = folder("memory");
  write_bytes(dir / "box.json", box_scene);
  const auto run = run_relrad("solve -q " + (dir / "box.json").string() + " -o " +
                                  (dir / "x.vtp").string() +
                                  " --refine-rounds 5 --refine-jump 0.0001 --min-element 0.001",
                              "RELRAD_MEMORY_LIMIT_MB=200");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("subdivision round"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("--max-elements"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "x.vtp"));
  fs::remove_all(dir);
}

TEST(SolveCli, AccuracyOptionsOutOfRangeAreUsageErrors) {
  const fs::path dir = folder("range");
  write_bytes(dir / "box.json", box_scene);
  for (const char* bad : {"--link-threshold 0", "--link-threshold 2", "--refine-rounds 9",
                          "--emitter-link-threshold -0.1", "--emitter-link-threshold 2",
                          "--refine-jump -1", "--split-levels 0", "--split-levels 5",
                          "--min-element -0.1", "--max-elements 0"}) {
    const auto run = run_relrad("solve -q " + (dir / "box.json").string() + " -o " +
                                (dir / "x.vtp").string() + " " + bad);
    EXPECT_EQ(run.exit_code, 2) << bad << "\n" << run.output;
    EXPECT_FALSE(fs::exists(dir / "x.vtp")) << bad;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace relrad
