// Issue 13, classes 2 and 4, through the relrad binary: extreme magnitudes are refused at the
// file and place (no abort: OpenMesh and Embree assert on them), and the memory guard refuses
// before meshing, counts spectral channels and refuses a cap that is not a positive number.
#include <gtest/gtest.h>

#include <chrono>

#include "test_robust_support.hpp"

namespace relrad {
namespace {

using namespace robust;

std::string scene_with(const std::string& shape, int patch_count = 200) {
  return R"({"format_version": 1, "wavelengths": {"max_beta": 0.5, "bins": 8},
  "meshing": {"patch_count": )" + std::to_string(patch_count) + R"(},
  "materials": {"m": {"reflectance": 0.5, "emission": {"type": "uniform", "value": 1}}},
  "shapes": [)" + shape + "]}";
}

class Range : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder = new TempFolder("range");
    const fs::path& d = folder->path;
    write_bytes(d / "scene.json", sphere_scene(300, 8));
    ASSERT_EQ(run_relrad("solve -q " + (d / "scene.json").string() + " -o " +
                         (d / "solution.vtp").string()).exit_code, 0);
  }
  static void TearDownTestSuite() { delete folder; }

  /// Runs relrad; expects the exit code, every part in the output and no crash.
  static void expect(const std::string& arguments, int exit_code,
                     const std::vector<std::string>& parts, const std::string& env = "") {
    const CliRun r = run_relrad(arguments, env);
    SCOPED_TRACE(arguments + "\n" + r.output);
    EXPECT_EQ(r.exit_code, exit_code);
    for (const std::string& part : parts) EXPECT_NE(r.output.find(part), std::string::npos) << part;
    for (const char* crash : {"Assertion", "Aborted", "terminate called", "Sanitizer"})
      EXPECT_EQ(r.output.find(crash), std::string::npos) << crash;
  }

  static std::string file(const std::string& name, const std::string& bytes) {
    write_bytes(folder->path / name, bytes);
    return (folder->path / name).string();
  }

  static std::string solution() { return (folder->path / "solution.vtp").string(); }

  static TempFolder* folder;
};
TempFolder* Range::folder = nullptr;

TEST_F(Range, TinySphereIsRefusedNotAborted) {
  const std::string s = file("tiny.json", scene_with(
      R"({"type": "sphere", "center": [0, 0, 0], "radius": 1e-200, "material": "m"})"));
  expect("check " + s, 1, {"tiny.json:/shapes", "m across"});
  expect("solve " + s + " -o " + (folder->path / "x.vtp").string(), 1, {"tiny.json:/shapes"});
}

TEST_F(Range, DenormalObjIsRefusedNotAborted) {
  file("denormal.obj", "v 0 0 0\nv 1e-310 0 0\nv 0 1e-310 0\nv 1e-310 1e-310 0\nf 1 2 3\nf 2 4 3\n");
  const std::string s = file("denormal.json", scene_with(
      R"({"type": "mesh", "file": "denormal.obj", "material": "m"})"));
  expect("check " + s, 1, {"denormal.json:/shapes", "m across"});
}

TEST_F(Range, HugeRectangleNamesEachKey) {
  const std::string s = file("huge.json", scene_with(
      R"({"type": "rectangle", "corner": [1e308, 1e308, 1e308], "u": [1e308, 0, 0],
          "v": [0, 1e308, 0], "material": "m"})"));
  expect("check " + s, 1, {"huge.json:/shapes/0/corner", "huge.json:/shapes/0/u",
                           "huge.json:/shapes/0/v", "1e+12 m"});
}

TEST_F(Range, TransformBeyondTheRangeNamesTheTransform) {
  const std::string s = file("far.json", scene_with(
      R"({"type": "rectangle", "corner": [0, 0, 0], "u": [1e10, 0, 0], "v": [0, 1, 0],
          "transform": {"scale": 1000}, "material": "m"})"));
  expect("check " + s, 1, {"far.json:/shapes/0/transform", "1e+13"});
}

TEST_F(Range, ObjVertexBeyondTheRangeNamesTheLine) {
  file("far.obj", "v 0 0 0\nv 1 0 0\nv 0 2e12 0\nf 1 2 3\n");
  const std::string s = file("farobj.json", scene_with(
      R"({"type": "mesh", "file": "far.obj", "material": "m"})"));
  expect("check " + s, 1, {"far.obj:3", "y = 2e+12 m"});
}

TEST_F(Range, SmallShapeInALargeSceneIsRefused) {
  const std::string s = file("speck.json", scene_with(
      R"({"type": "sphere", "center": [0, 0, 0], "radius": 1000, "material": "m"},
         {"type": "sphere", "center": [0, 0, 0], "radius": 1e-6, "material": "m"})"));
  expect("check " + s, 1, {"speck.json:/shapes/1", "of the scene's scale"});
}

TEST_F(Range, ObserverPositionsBeyondTheRange) {
  expect("view " + solution() + " -o " + (folder->path / "a.png").string() +
             " --position 1e39,1,0 --forward -1,0,0", 2, {"--position", "1e+39"});
  expect("view " + solution() + " -o " + (folder->path / "a.png").string() +
             " --position 1e308,1,0 --forward -1,0,0", 2, {"--position"});
  expect("probe " + solution() + " --position 1e308,1,0 --direction -1,0,0", 2, {"--position"});
  expect("probe " + solution() + " --position 0,0,0 --look-at 0,0,1e20", 2, {"--look-at"});
  const std::string obs = file("far_observer.json", R"({"position": [0, 0, 1e13]})");
  expect("probe " + solution() + " --direction 1,0,0 --observer " + obs, 1,
         {"far_observer.json:/position"});
  // At the edge of the range the ray is traced (no abort) and misses the 1 m sphere or hits it.
  expect("probe " + solution() + " --position 1e12,1,0 --direction -1,0,0", 0, {"\"doppler\""});
}

TEST_F(Range, FlyPathBeyondTheRange) {
  const std::string path = file("far_path.json", R"({"format_version": 1,
    "worldline": {"type": "uniform", "start_m": [0, 0, 3], "beta": [0, 0, 0.5]},
    "frames": {"count": 3, "duration_s": 1e300}})");
  expect("fly " + solution() + " " + path + " -o " + (folder->path / "fly").string(), 1,
         {"far_path.json:/frames/duration_s"});
  const std::string turning = file("turning.json", R"({"format_version": 1,
    "worldline": {"type": "hyperbolic", "start_m": [0, 0, 3], "direction": [0, 0, 1],
                  "acceleration_m_s2": 1e-3, "initial_beta": -0.9},
    "frames": {"count": 3, "duration_s": 1e13}})");
  expect("fly " + solution() + " " + turning + " -o " + (folder->path / "fly").string(), 1,
         {"turning.json:/frames/duration_s"});
  EXPECT_FALSE(fs::exists(folder->path / "fly" / "frame_000000.png"));
}

TEST_F(Range, MemoryCapMustBeAPositiveNumber) {
  for (const char* cap : {"0", "abc", "-5", "12MB"})
    expect("check " + (folder->path / "scene.json").string(), 1,
           {"RELRAD_MEMORY_LIMIT_MB=", "must be a number of MB > 0"},
           std::string("RELRAD_MEMORY_LIMIT_MB=") + cap);
}

// patch_count 10M under 500 MB: refused from the scene, before meshing (which took minutes).
TEST_F(Range, MemoryGuardRefusesBeforeMeshing) {
  const std::string s = file("huge_count.json", sphere_scene(10000000, 8));
  const auto start = std::chrono::steady_clock::now();
  expect("solve " + s + " -o " + (folder->path / "x.vtp").string(), 1,
         {"solving", "meshing.patch_count", "meshing (CGAL"}, "RELRAD_MEMORY_LIMIT_MB=500");
  expect("check " + s, 1, {"meshing", "meshing.patch_count"}, "RELRAD_MEMORY_LIMIT_MB=500");
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  EXPECT_LT(took.count(), 30.0);  // meshing 10M patches takes minutes
}

// 1024x1024 pixels with 64 spectral channels need ~580 MB of image buffers: refused under a
// 300 MB cap, while the same image without channels (~46 MB) is not.
TEST_F(Range, ImageEstimateCountsSpectralChannels) {
  std::string nm = "400";
  for (int w = 405; w <= 715; w += 5) nm += "," + std::to_string(w);
  const std::string out = (folder->path / "v.exr").string();
  expect("view -q " + solution() + " --size 1024x1024 --wavelengths " + nm + " -o " + out, 1,
         {"64 spectral channels", "--wavelengths"}, "RELRAD_MEMORY_LIMIT_MB=300");
  expect("view -q " + solution() + " --size 1024x1024 -o " + out, 0, {},
         "RELRAD_MEMORY_LIMIT_MB=300");
}

}  // namespace
}  // namespace relrad
