// `relrad view` and `relrad probe` as a user runs them: images read back with exrheader and
// oiiotool, probe JSON, exit codes for bad observers and missing files.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "io/formats/solution/solution_file.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

using robust::CliRun;
using robust::run_command;

CliRun relrad(const std::string& arguments) { return robust::run_relrad(arguments); }

/// A closed glowing sphere (uniform emission 1 W m^-2 sr^-1 nm^-1, reflectance 0.5), small
/// enough to solve in a moment, on a grid for observers up to 0.9c; solved once per suite.
class ViewCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = std::filesystem::temp_directory_path() / ("relrad_view_cli_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "scene.json") << R"({
      "format_version": 1,
      "wavelengths": {"max_beta": 0.9, "bins": 16},
      "meshing": {"patch_count": 300},
      "materials": {
        "glow": {"reflectance": 0.5, "emission": {"type": "uniform", "value": 1.0}}
      },
      "shapes": [
        {"type": "sphere", "name": "enclosure", "center": [0, 0, 0], "radius": 1.0,
         "inward": true, "material": "glow"}
      ]
    })";
    solved = relrad("solve " + (dir / "scene.json").string() + " -o " + solution() + " -q");
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir); }
  void SetUp() override { ASSERT_EQ(solved.exit_code, 0) << solved.output; }

  static std::string solution() { return (dir / "solution.vtp").string(); }
  static std::string file(const char* name) { return (dir / name).string(); }

  static inline std::filesystem::path dir;
  static inline CliRun solved;
};

const char* observer = " --position 0.1,0,0 --beta 0.5,0.2,0 --forward 1,0,0 --up 0,1,0 --size 32x24 ";

TEST_F(ViewCli, ExrHasChannelsAndMetadata) {
  const CliRun view = relrad("view " + solution() + observer +
                             "--wavelengths 450,550.5 -q -o " + file("x.exr"));
  ASSERT_EQ(view.exit_code, 0) << view.output;
  const CliRun header = run_command("exrheader " + file("x.exr"));
  ASSERT_EQ(header.exit_code, 0) << header.output;
  for (const char* channel : {"R", "G", "B", "X", "Y", "Z", "L", "S0.450,000nm", "S0.550,500nm"})
    EXPECT_NE(header.output.find(std::string("  ") + channel + ", 32-bit floating-point"),
              std::string::npos) << channel << "\n" << header.output;
  EXPECT_NE(header.output.find("dataWindow (type box2i): (0 0) - (31 23)"), std::string::npos)
      << header.output;
  const CliRun info = run_command("oiiotool --info -v " + file("x.exr"));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("32 x   24, 9 channel, float openexr"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("channel list: R, G, B, X, Y, Z, L, S0.450,000nm, S0.550,500nm"),
            std::string::npos) << info.output;
  for (const char* attribute : {"relrad:beta: 0.5, 0.2, 0", "relrad:position_m: 0.1, 0, 0",
                                "relrad:solution: \"solution.vtp\"", "spectralLayoutVersion: \"1.0\"",
                                "relrad:mode: \"full\"", "relrad:units:XYZ", "cd m^-2",
                                "relrad:units:L", "W m^-2 sr^-1", "relrad:units:spectral",
                                "W m^-2 sr^-1 nm^-1", "relrad:solution"})
    EXPECT_NE(info.output.find(attribute), std::string::npos) << attribute << "\n" << info.output;
}

TEST_F(ViewCli, CommandLineOverridesTheObserverFileEvenAtDefaults) {
  std::ofstream(file("obs.json")) << R"({"position": [0.1, 0, 0], "forward": [1, 0, 0],
                                        "size": "16x12", "spp": 2, "fov_deg": 70})";
  // Only the file: its size.
  ASSERT_EQ(relrad("view " + solution() + " --observer " + file("obs.json") + " -q -o " +
                   file("o1.exr")).exit_code, 0);
  // --size and --spp given at their default values still override the file.
  ASSERT_EQ(relrad("view " + solution() + " --observer " + file("obs.json") +
                   " --size 640x480 --spp 1 -q -o " + file("o2.exr")).exit_code, 0);
  const CliRun file_only = run_command("oiiotool --info " + file("o1.exr"));
  const CliRun overridden = run_command("oiiotool --info " + file("o2.exr"));
  EXPECT_NE(file_only.output.find("16 x   12"), std::string::npos) << file_only.output;
  EXPECT_NE(overridden.output.find("640 x  480"), std::string::npos) << overridden.output;
}

TEST_F(ViewCli, ModeIsRecordedAndPngIsEightBitSrgb) {
  const CliRun view = relrad("view " + solution() + observer + "--mode chang1996 -q -o " +
                             file("x.png") + " -o " + file("y.exr"));
  ASSERT_EQ(view.exit_code, 0) << view.output;
  const CliRun png = run_command("oiiotool --info -v " + file("x.png"));
  ASSERT_EQ(png.exit_code, 0) << png.output;
  EXPECT_NE(png.output.find("32 x   24, 3 channel, uint8 png"), std::string::npos) << png.output;
  EXPECT_NE(png.output.find("relrad:mode: \"chang1996\""), std::string::npos) << png.output;
  EXPECT_NE(png.output.find("oiio:ColorSpace: \"sRGB\""), std::string::npos) << png.output;
  EXPECT_NE(png.output.find("relrad:exposure"), std::string::npos) << png.output;
  const CliRun exr = run_command("oiiotool --info -v " + file("y.exr"));
  EXPECT_NE(exr.output.find("relrad:mode: \"chang1996\""), std::string::npos) << exr.output;
}

TEST_F(ViewCli, ProbePrintsJsonWithDopplerFactor) {
  const Eigen::Vector3d beta(0.3, -0.4, 0.2), direction(1.0, -1.0, 0.5);
  const CliRun probe = relrad("probe " + solution() +
                              " --position 0,0.2,0 --beta 0.3,-0.4,0.2 --direction 1,-1,0.5");
  ASSERT_EQ(probe.exit_code, 0) << probe.output;
  const nlohmann::json j = nlohmann::json::parse(probe.output);
  // D = gamma (1 - beta . d') with d' the unit viewing direction in the observer frame (Eq. 6).
  const double gamma = 1.0 / std::sqrt(1.0 - beta.squaredNorm());
  const double d = gamma * (1.0 - beta.dot(direction.normalized()));
  EXPECT_NEAR(j.at("doppler").get<double>(), d, 1e-12);
  EXPECT_NEAR(j.at("gamma").get<double>(), gamma, 1e-12);
  ASSERT_GT(std::abs(d - gamma), 0.1);  // the direction is not one where D happens to be gamma
  ASSERT_TRUE(j.at("hit").is_object());
  EXPECT_TRUE(j.at("hit").at("front_side").get<bool>());
  const auto& spectral = j.at("spectral_radiance");
  ASSERT_EQ(spectral.size(), 3u);  // the default 450, 550, 650 nm
  for (const auto& s : spectral) EXPECT_GT(s.at("radiance").get<double>(), 0.0);
  EXPECT_EQ(j.at("luminance_cd_m2").get<double>(), j.at("xyz").at(1).get<double>());
  EXPECT_EQ(j.at("direction_scene").size(), 3u);
}

TEST_F(ViewCli, ProbeLookAtSeesTheScenePointWhereAberrationPutsIt) {
  // A point on the sphere (radius 1 m), probed by --look-at from a moving observer: the ray
  // must end at that point, and the observer-frame direction is the aberrated scene direction.
  const Eigen::Vector3d eye(0.0, 0.2, 0.0), beta(0.6, 0.0, 0.3);
  const Eigen::Vector3d point = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const CliRun probe = relrad("probe " + solution() + " --position 0,0.2,0 --beta 0.6,0,0.3" +
                              " --look-at " + std::to_string(point.x()) + "," +
                              std::to_string(point.y()) + "," + std::to_string(point.z()));
  ASSERT_EQ(probe.exit_code, 0) << probe.output;
  const nlohmann::json j = nlohmann::json::parse(probe.output);
  auto vec = [](const nlohmann::json& a) { return Eigen::Vector3d(a[0], a[1], a[2]); };
  const Eigen::Vector3d d_scene = (point - eye).normalized();
  // 1e-5: the point is given to 6 decimals on the command line.
  EXPECT_LT((vec(j.at("direction_scene")) - d_scene).norm(), 1e-5);
  // Patches are flat facets inscribed in the sphere: the hit lies on the ray to the point, and
  // inside the sphere by at most the depth of the deepest facet, 1 - sqrt(1 - R^2) for its
  // circumradius R (measured on the solution's own mesh).
  const Eigen::Vector3d hit = vec(j.at("hit").at("point_m"));
  EXPECT_LT((hit - eye).cross(d_scene).norm(), 1e-5);
  const Solution solved = read_solution(solution());
  double deepest = 0.0;
  for (int f = 0; f < solved.scene.mesh.face_count(); ++f) {
    const auto [a, b, c] = solved.scene.mesh.triangle(f);
    const Eigen::Vector3d pa = solved.scene.mesh.point(a), pb = solved.scene.mesh.point(b),
                          pc = solved.scene.mesh.point(c);
    const double twice_area = (pb - pa).cross(pc - pa).norm();
    const double r = (pb - pa).norm() * (pc - pb).norm() * (pa - pc).norm() / (2.0 * twice_area);
    deepest = std::max(deepest, 1.0 - std::sqrt(std::max(0.0, 1.0 - r * r)));
  }
  EXPECT_LE(hit.norm(), 1.0 + 1e-6);  // float vertices and ray distances: ~1e-7 m
  EXPECT_GE(hit.norm(), 1.0 - deepest - 1e-6);
  const Eigen::Vector3d d_observer = vec(j.at("direction_observer"));
  EXPECT_GT((d_observer - d_scene).norm(), 0.1);  // aberration moved it
  const double gamma = 1.0 / std::sqrt(1.0 - beta.squaredNorm());
  EXPECT_NEAR(j.at("doppler").get<double>(), gamma * (1.0 - beta.dot(d_observer)), 1e-12);
  const CliRun both =
      relrad("probe " + solution() + " --direction 1,0,0 --look-at 0,0,1 --position 0,0,0");
  EXPECT_EQ(both.exit_code, 2) << both.output;
  const CliRun neither = relrad("probe " + solution() + " --position 0,0,0");
  EXPECT_EQ(neither.exit_code, 2) << neither.output;
  EXPECT_NE(neither.output.find("--look-at"), std::string::npos) << neither.output;
}

TEST_F(ViewCli, BadObserverIsAUsageError) {
  const std::string out = " -q -o " + file("bad.exr");
  struct Case {
    const char* options;
    const char* says;
  };
  for (const Case& c : {Case{"--beta 1,0,0", "|beta| must be < 1"},
                        Case{"--beta 0.6,0.8,0.01", "|beta| must be < 1"},
                        Case{"--fov 0", "(0, 180)"}, Case{"--fov 180", "(0, 180)"},
                        Case{"--size 0x10", "1..32768"}, Case{"--size 10", "WIDTHxHEIGHT"}}) {
    const CliRun r = relrad("view " + solution() + " --position 0,0,0 " + c.options + out);
    EXPECT_EQ(r.exit_code, 2) << c.options << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.options << "\n" << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(file("bad.exr")));
  const CliRun probe = relrad("probe " + solution() + " --position 0,0,0 --beta 0,0,1 --direction 1,0,0");
  EXPECT_EQ(probe.exit_code, 2) << probe.output;
}

TEST_F(ViewCli, WroteLinesNameEveryFileWritten) {
  const std::string png = (dir / "w.png").string(), exr = (dir / "w.exr").string(),
                    fields = (dir / "w_fields.vtp").string(), mesh = (dir / "w_apparent.vtp").string();
  const CliRun r = relrad("view " + solution() + " --size 16x12 --beta 0,0,0.5 -o " + png + " -o " +
                          exr + " --fields " + fields + " --apparent-mesh " + mesh);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string& file : {png, exr, fields, mesh}) {
    EXPECT_NE(r.output.find("wrote " + file + "\n"), std::string::npos) << file << "\n" << r.output;
    EXPECT_TRUE(std::filesystem::exists(file)) << file;
  }
}

TEST_F(ViewCli, MistypedCommandsAndOptionsGetTheNearestName) {
  const CliRun command = relrad("sovle x.json -o x.vtp");
  EXPECT_EQ(command.exit_code, 2);
  EXPECT_NE(command.output.find("unknown command \"sovle\"; did you mean \"solve\"?"),
            std::string::npos) << command.output;
  const CliRun option = relrad("view " + solution() + " --betta 0,0,0.5 -o x.png");
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_NE(option.output.find("unknown option \"--betta\" for \"relrad view\"; did you mean \"--beta\"?"),
            std::string::npos) << option.output;
  // Far from every name: the commands are listed instead.
  const CliRun far = relrad("xyzzy");
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_NE(far.output.find("the commands are check, solve, view, probe, fly"), std::string::npos)
      << far.output;
}

TEST_F(ViewCli, HelpShowsEveryDefault) {
  const CliRun view = relrad("view --help");
  ASSERT_EQ(view.exit_code, 0);
  for (const char* shown : {"(default: 16)", "(default: 640x480)", "(default: 40)",
                            "(default: 0,0,0)", "(default: full)", "(default: 0.02)"})
    EXPECT_NE(view.output.find(shown), std::string::npos) << shown << "\n" << view.output;
  const CliRun solve = relrad("solve --help");
  for (const char* option : {"--tolerance", "--max-iterations", "--link-threshold", "--seed"}) {
    const auto at = solve.output.find(option);
    ASSERT_NE(at, std::string::npos) << option;
    const auto next = solve.output.find("\n  -", at);  // the next option's line
    EXPECT_NE(solve.output.substr(at, next - at).find("(default: "), std::string::npos)
        << option << "\n" << solve.output;
  }
  const CliRun fly = relrad("fly --help");
  EXPECT_NE(fly.output.find("A:B"), std::string::npos) << fly.output;
  EXPECT_NE(fly.output.find("--fps FLOAT:POSITIVE        Frame rate of the mp4 (default: 30)"),
            std::string::npos) << fly.output;
}

TEST_F(ViewCli, MissingSolutionIsAnInputError) {
  const std::string missing = file("no_such_solution.vtp");
  const CliRun view = relrad("view " + missing + " -q -o " + file("m.exr"));
  EXPECT_EQ(view.exit_code, 1) << view.output;
  EXPECT_NE(view.output.find("no_such_solution.vtp"), std::string::npos) << view.output;
  const CliRun probe = relrad("probe " + missing + " --direction 1,0,0");
  EXPECT_EQ(probe.exit_code, 1) << probe.output;
  std::ofstream(dir / "path.json") << R"({"format_version": 1,
    "worldline": {"type": "uniform", "start_m": [0, 0, 0], "beta": [0, 0, 0.5]},
    "frames": {"count": 2, "duration_s": 1e-9}})";
  const CliRun fly = relrad("fly " + missing + " " + file("path.json") + " -q -o " + file("fly"));
  EXPECT_EQ(fly.exit_code, 1) << fly.output;
  EXPECT_NE(fly.output.find("no_such_solution.vtp"), std::string::npos) << fly.output;
  const CliRun no_path = relrad("fly " + solution() + " " + file("no_path.json") + " -q -o " +
                                file("fly"));
  EXPECT_EQ(no_path.exit_code, 1) << no_path.output;
  EXPECT_NE(no_path.output.find("no_path.json"), std::string::npos) << no_path.output;
}

}  // namespace
}  // namespace relrad
