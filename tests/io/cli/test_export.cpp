// `relrad export`: the browser viewer folder (complete, replaced whole, never over a foreign
// folder or its own input) and the glTF binary, read back by an independent reader
// (tests/io/formats/gltf/read_glb.py: Python struct + json).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/formats/solution/solution_file.hpp"
#include "radiosity/cie.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

namespace fs = std::filesystem;
using robust::CliRun;

CliRun relrad(const std::string& arguments) { return robust::run_relrad(arguments); }

/// A glowing closed sphere on 10 bins (not a multiple of 4: the last _RADIOSITY_ is padded).
class ExportCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("relrad_export_cli_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "scene.json") << R"({
      "format_version": 1,
      "wavelengths": {"max_beta": 0.5, "bins": 10},
      "meshing": {"patch_count": 200},
      "materials": {"glow": {"reflectance": 0.5, "emission": {"type": "blackbody", "temperature_k": 4000}}},
      "shapes": [{"type": "sphere", "name": "enclosure", "center": [0, 0, 0], "radius": 1.0,
                  "inward": true, "material": "glow"}]
    })";
    solved = relrad("solve " + (dir / "scene.json").string() + " -o " + path("s.vtp") + " -q");
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }
  void SetUp() override { ASSERT_EQ(solved.exit_code, 0) << solved.output; }
  static std::string path(const char* name) { return (dir / name).string(); }
  /// Files in dir whose name holds the temporary marker of io/guards/atomic_file.
  static int leftovers() {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir))
      n += e.path().filename().string().find("relrad-tmp") != std::string::npos;
    return n;
  }
  static inline fs::path dir;
  static inline CliRun solved;
};

TEST_F(ExportCli, WritesTheWholeViewerFolderAndReplacesAnEarlierExport) {
  const CliRun r = relrad("export " + path("s.vtp") + " -o " + path("viewer") + "/ --position 0,0,0.2 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"index.html", "viewer.js", "renderer.js", "colour.js", "colour_check.html", "scene.js", "relrad-viewer.txt"})
    EXPECT_TRUE(fs::is_regular_file(dir / "viewer" / f)) << f;
  std::ifstream scene(dir / "viewer" / "scene.js");
  std::string text((std::istreambuf_iterator<char>(scene)), {});
  EXPECT_NE(text.find("relradScene(\"UkVMUkFEVzE"), std::string::npos);  // base64 of "RELRADW1"
  // The page loads only files beside it: no network, no CDN.
  for (const char* f : {"index.html", "viewer.js", "renderer.js", "colour.js"}) {
    std::ifstream in(dir / "viewer" / f);
    std::string page((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(page.find("http"), std::string::npos) << f;
  }
  const CliRun again = relrad("export " + path("s.vtp") + " -o " + path("viewer") + " -q");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "viewer" / "scene.js"));
  EXPECT_EQ(leftovers(), 0);
}

TEST_F(ExportCli, RefusesAForeignFolderAndItsOwnInputFolder) {
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "keep me";
  const CliRun r = relrad("export " + path("s.vtp") + " -o " + path("mine") + "/");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("not an empty folder or an earlier relrad export"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "mine" / "notes.txt"));
  EXPECT_EQ(leftovers(), 0);
  const CliRun inside = relrad("export " + path("s.vtp") + " -o " + dir.string() + "/");
  EXPECT_EQ(inside.exit_code, 1);
  EXPECT_NE(inside.output.find("holds the input"), std::string::npos) << inside.output;
}

TEST_F(ExportCli, BadInputAndUsageErrors) {
  const CliRun missing = relrad("export " + path("none.vtp") + " -o " + path("x.glb"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("none.vtp"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "x.glb"));
  std::ofstream(dir / "junk.vtp") << "not a solution";
  const CliRun junk = relrad("export " + path("junk.vtp") + " -o " + path("junk_viewer") + "/");
  EXPECT_EQ(junk.exit_code, 1);
  EXPECT_NE(junk.output.find("junk.vtp"), std::string::npos) << junk.output;
  EXPECT_FALSE(fs::exists(dir / "junk_viewer"));
  const CliRun png = relrad("export " + path("s.vtp") + " -o " + path("x.png"));
  EXPECT_EQ(png.exit_code, 2) << png.output;
  const CliRun over = relrad("export " + path("s.vtp") + " -o " + path("s.vtp"));
  EXPECT_NE(over.exit_code, 0);
  EXPECT_EQ(leftovers(), 0);
}

TEST_F(ExportCli, GlbReadsBackWithTheSolutionsRadiosity) {
  const CliRun r = relrad("export " + path("s.vtp") + " -o " + path("s.glb") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Solution solution = read_solution(path("s.vtp"));
  const int last = solution.scene.mesh.vertex_count() - 1;
  const CliRun read = robust::run_command("python3 " + std::string(RELRAD_SOURCE_DIR) +
                                          "/tests/io/formats/gltf/read_glb.py " + path("s.glb") +
                                          " 0 " + std::to_string(last));
  ASSERT_EQ(read.exit_code, 0) << read.output;
  const nlohmann::json j = nlohmann::json::parse(read.output);
  EXPECT_EQ(j["vertices"], solution.scene.mesh.vertex_count());
  EXPECT_EQ(j["triangles"], solution.scene.mesh.face_count());
  const std::vector<std::string> attributes = {"COLOR_0", "NORMAL", "POSITION", "_RADIOSITY_0",
                                               "_RADIOSITY_1", "_RADIOSITY_2"};
  EXPECT_EQ(j["attributes"].get<std::vector<std::string>>(), attributes);  // 10 bins: 3 VEC4
  EXPECT_GE(j["colour_min"].get<double>(), 0.0);
  EXPECT_LE(j["colour_max"].get<double>(), 1.0);
  EXPECT_GT(j["colour_max"].get<double>(), 0.0);
  EXPECT_LT(j["normal_length_max_error"].get<double>(), 1e-6);
  EXPECT_TRUE(j["unlit"].get<bool>());
  EXPECT_EQ(j["bin_edges_nm"].get<std::vector<double>>(), solution.scene.grid.edges_nm());
  for (int v : {0, last}) {
    const auto& vertex = j["vertex"][std::to_string(v)];
    const auto radiosity = vertex["radiosity"].get<std::vector<double>>();
    ASSERT_EQ(radiosity.size(), 10u);
    for (int i = 0; i < 10; ++i) EXPECT_EQ(radiosity[i], solution.vertex_reflected(v, i)) << v << " " << i;
    EXPECT_EQ(vertex["padding"].get<std::vector<double>>(), std::vector<double>(2, 0.0));
    const auto p = vertex["position"].get<std::vector<double>>();
    for (int c = 0; c < 3; ++c) EXPECT_EQ(p[c], static_cast<float>(solution.scene.mesh.point(v)[c]));
  }
}

}  // namespace
}  // namespace relrad
