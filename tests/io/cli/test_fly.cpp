// `relrad view --fields/--apparent-mesh` and `relrad fly` as a user runs them: files read back
// with python3-vtk9, agreement with `relrad probe`, shards and resumed runs identical to one run.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "test_robust_support.hpp"
#include "view/aberration.hpp"
#include "view/tonemap.hpp"
#include "view/lorentz.hpp"

namespace relrad {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using robust::CliRun;
using robust::read_bytes;

CliRun shell(const std::string& command) { return robust::run_command(command); }
CliRun relrad(const std::string& arguments) { return robust::run_relrad(arguments); }

json read_vtk(const fs::path& file) {
  const CliRun r =
      shell("/usr/bin/python3 " RELRAD_SOURCE_DIR "/tests/io/formats/fields/read_fields.py " + file.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return json::parse(r.output);
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

/// Every file of a folder and its bytes.
std::map<std::string, std::string> folder(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    files[e.path().filename().string()] = read_bytes(e.path());
  }
  return files;
}

/// A small open box with a ceiling light and a block, solved once for the whole suite.
class FlyCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("relrad_fly_test_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    write_text(dir / "box.json", R"({
      "format_version": 1,
      "wavelengths": {"max_beta": 0.6, "bins": 16},
      "meshing": {"patch_size": 0.2},
      "materials": {"white": {"reflectance": 0.7},
                    "lamp": {"reflectance": 0.5, "emission": {"type": "blackbody", "temperature_k": 4000}}},
      "shapes": [
        {"type": "rectangle", "name": "floor", "corner": [0, 0, 0], "u": [0, 0, 1], "v": [1, 0, 0], "material": "white"},
        {"type": "rectangle", "name": "back", "corner": [0, 0, 1], "u": [0, 1, 0], "v": [1, 0, 0], "material": "white"},
        {"type": "rectangle", "name": "lamp", "corner": [0.3, 1, 0.3], "u": [0.4, 0, 0], "v": [0, 0, 0.4], "material": "lamp"},
        {"type": "box", "name": "block", "min": [0.5, 0, 0.4], "max": [0.8, 0.4, 0.7], "material": "white"}
      ]})");
    const CliRun r =
        relrad("solve " + (dir / "box.json").string() + " -o " + (dir / "box.vtp").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // 30 frames at equal proper time along a uniform path at 0.5c, looking along the motion.
    write_text(dir / "path.json", R"({
      "format_version": 1,
      "worldline": {"type": "uniform", "start_m": [0.4, 0.5, -1.5], "beta": [0, 0, 0.5]},
      "camera": {"orientation": "velocity"},
      "frames": {"count": 30, "duration_s": 5e-9}
    })");
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }

  static std::string solution() { return (dir / "box.vtp").string(); }
  static std::string path() { return (dir / "path.json").string(); }
  static fs::path dir;
};
fs::path FlyCli::dir;

TEST_F(FlyCli, ViewFieldsMatchProbeAtPatchCentres) {
  const std::string observer = " --position 0.4,0.5,-1 --beta 0.1,-0.05,0.5 --forward 0,0,1";
  const CliRun r = relrad("view " + solution() + observer + " --size 32x24 -q -o " +
                          (dir / "v.png").string() + " --fields " + (dir / "f.vtp").string() +
                          " --apparent-mesh " + (dir / "a.vtp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json f = read_vtk(dir / "f.vtp");
  const auto& cd = f["cell_data"];
  const size_t cells = f["triangles"].size();
  for (const char* name : {"doppler", "luminance", "xyz", "linear_srgb", "rest_luminance", "gain",
                           "visible", "distance", "apparent_distance", "direction_observer"})
    ASSERT_EQ(cd[name]["values"].size(), cells) << name;
  EXPECT_EQ(f["field_data"]["observer_beta"], json({0.1, -0.05, 0.5}));
  int probed = 0;
  for (size_t i = 0; i < cells && probed < 6; i += 7) {
    if (cd["visible"]["values"][i][0] != 1) continue;
    ++probed;
    const auto& d = cd["direction_observer"]["values"][i];
    std::ostringstream dir_arg;
    dir_arg.precision(17);
    dir_arg << d[0].get<double>() << "," << d[1].get<double>() << "," << d[2].get<double>();
    const CliRun p = relrad("probe " + solution() +
                            " --position 0.4,0.5,-1 --beta 0.1,-0.05,0.5 "
                            "--direction " +
                            dir_arg.str());
    ASSERT_EQ(p.exit_code, 0) << p.output;
    const json probe = json::parse(p.output);
    EXPECT_EQ(probe["hit"]["patch"], i);
    // 1e-12: the same D through two formulae (scene-frame k, observer-frame d').
    EXPECT_NEAR(probe["doppler"].get<double>(), cd["doppler"]["values"][i][0].get<double>(), 1e-12);
    // The probe's float ray hits within ~1e-7 m of the centroid; luminance varies linearly
    // over the patch, so 1e-4 relative covers where it lands.
    const double lum = cd["luminance"]["values"][i][0];
    EXPECT_NEAR(probe["luminance_cd_m2"].get<double>(), lum, 1e-4 * lum);
  }
  EXPECT_GT(probed, 2);

  // Display colours: the PNG's exposure and curve applied to each patch's XYZ, as 8-bit sRGB.
  ASSERT_EQ(cd["display_srgb"]["type"], "unsigned char");
  EXPECT_EQ(cd["display_srgb"]["component_names"], json({"R", "G", "B"}));
  EXPECT_EQ(cd["linear_srgb"]["component_names"], json({"R", "G", "B"}));
  EXPECT_EQ(cd["xyz"]["component_names"], json({"X", "Y", "Z"}));
  ToneSettings tone;
  tone.exposure = f["field_data"]["tone_exposure"][0];
  EXPECT_EQ(f["field_data"]["tone_curve"][0], "clamp");
  EXPECT_GT(tone.exposure, 0.0);
  for (size_t i = 0; i < cells; ++i) {
    const auto& x = cd["xyz"]["values"][i];
    const std::array<std::uint8_t, 3> expected =
        display_srgb(Eigen::Vector3d(x[0].get<double>(), x[1].get<double>(), x[2].get<double>()), tone);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(cd["display_srgb"]["values"][i][c], expected[c]) << i;
  }
  // The exposure is the PNG's (its relrad:exposure text, shortest round-trip form).
  const CliRun png = shell("oiiotool --info -v " + (dir / "v.png").string());
  EXPECT_NE(png.output.find("relrad:exposure: \"" + json(tone.exposure).dump() + " per cd m^-2\""),
            std::string::npos) << png.output;
  EXPECT_FALSE(f["field_data"].contains("TimeValue"));  // a single view has no proper time

  // Apparent mesh: back from camera axes (x right, y up, z = -forward) to S', every point lies
  // along the aberration of its scene-frame direction.
  const json a = read_vtk(dir / "a.vtp");
  const auto& fd = a["field_data"];
  auto vec = [](const json& j, size_t at = 0) {
    return Eigen::Vector3d(j[at].get<double>(), j[at + 1].get<double>(), j[at + 2].get<double>());
  };
  const Eigen::Vector3d forward = vec(fd["camera_forward"]), right = vec(fd["camera_right"]),
                        up = vec(fd["camera_up"]), eye(0.4, 0.5, -1);
  const Aberration ab(Eigen::Vector3d(0.1, -0.05, 0.5));
  const auto& scene = a["point_data"]["scene_position"]["values"];
  ASSERT_EQ(scene.size(), a["points"].size());
  ASSERT_EQ(a["cell_data"]["display_srgb"]["type"], "unsigned char");
  // Colours are cell data, as in the fields file; the same exposure as the fields file's.
  for (const char* name : {"display_srgb", "linear_srgb", "xyz", "luminance", "doppler", "patch"})
    ASSERT_EQ(a["cell_data"][name]["values"].size(), a["triangles"].size()) << name;
  EXPECT_EQ(a["point_data"].size(), 1u);  // only scene_position
  EXPECT_EQ(a["field_data"]["tone_exposure"], f["field_data"]["tone_exposure"]);
  for (size_t v = 0; v < scene.size(); v += 13) {
    const Eigen::Vector3d p = vec(a["points"][v]);
    const Eigen::Vector3d x = p.x() * right + p.y() * up - p.z() * forward;
    const Eigen::Vector3d d = (vec(scene[v]) - eye).normalized();
    // 1e-12: rounding only (the file stores doubles).
    EXPECT_LT((x.normalized() - ab.view_to_observer(d)).norm(), 1e-12) << v;
  }
}

TEST_F(FlyCli, FramesJsonFollowsTheUniformPath) {
  const fs::path out = dir / "single";
  const CliRun r = relrad("fly " + solution() + " " + path() + " -o " + out.string() +
                          " --size 16x12 --fields -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json log = json::parse(read_bytes(out / "frames.json"));
  ASSERT_EQ(log["frames"].size(), 30u);
  EXPECT_TRUE(log["complete"].get<bool>());
  const double gamma = 1.0 / std::sqrt(1.0 - 0.25);
  for (int k = 0; k < 30; ++k) {
    const json& f = log["frames"][k];
    const double tau = 5e-9 * k / 29, t = f["t_s"];
    // tau_k = t_k / gamma and x_k = x0 + v t_k; 1e-15 relative: a few roundings.
    EXPECT_NEAR(f["tau_s"].get<double>(), tau, 1e-15 * 5e-9);
    EXPECT_NEAR(t / gamma, tau, 1e-15 * 5e-9);
    EXPECT_NEAR(f["position_m"][2].get<double>(), -1.5 + 0.5 * speed_of_light * t, 1e-14);
    EXPECT_NEAR(f["gamma"].get<double>(), gamma, 1e-15);
    EXPECT_TRUE(fs::exists(out / f["files"][0].get<std::string>()));
  }
  // The collection puts the field files on ParaView's time axis at their proper times.
  const json pvd = read_vtk(out / "fields.pvd");
  ASSERT_EQ(pvd["steps"].size(), 30u);
  EXPECT_EQ(pvd["steps"][29]["timestep"].get<double>(), log["frames"][29]["tau_s"].get<double>());
  EXPECT_GT(pvd["steps"][0]["cells"].get<int>(), 0);
  // Each file carries its time too (TimeValue), for a file series opened without the .pvd.
  for (int k : {0, 17, 29})
    EXPECT_EQ(read_vtk(out / pvd["steps"][k]["file"].get<std::string>())["field_data"]["TimeValue"],
              json({log["frames"][k]["tau_s"].get<double>()})) << k;
}

TEST_F(FlyCli, WroteLinesNameEveryKindOfFileWritten) {
  const fs::path out = dir / "wrote";
  const CliRun r = relrad("fly " + solution() + " " + path() + " --size 16x12 --fields " +
                          "--apparent-mesh --frames 3:6 -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* kind : {"frame_000003.png ... frame_000005.png (3 files)",
                           "fields_000003.vtp ... fields_000005.vtp (3 files)",
                           "apparent_000003.vtp ... apparent_000005.vtp (3 files)",
                           "frame_000003.json ... frame_000005.json (3 files)"})
    EXPECT_NE(r.output.find("wrote " + (out / kind).string() + "\n"), std::string::npos)
        << kind << "\n" << r.output;
  for (const char* file : {"frames.json", "fields.pvd", "apparent.pvd"}) {
    EXPECT_NE(r.output.find("wrote " + (out / file).string() + "\n"), std::string::npos)
        << file << "\n" << r.output;
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
}

TEST_F(FlyCli, ShardsGiveBitwiseTheFilesOfOneRun) {
  const std::string common = " --size 16x12 --fields --exr -q -o ";
  const fs::path one = dir / "one", shards = dir / "shards";
  ASSERT_EQ(relrad("fly " + solution() + " " + path() + common + one.string()).exit_code, 0);
  // Shards in any order, one of them run twice (the rerun skips its complete frames), and one
  // past the end of the path (a farm's array larger than the path), which renders nothing.
  for (const char* range : {"20:", "0:7", "40:50", "7:20", "0:7"}) {
    const CliRun r = relrad("fly " + solution() + " " + path() + common + shards.string() +
                            " --frames " + range);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    if (std::string(range) == "40:50") {  // not silent: it says which frames exist
      EXPECT_NE(r.output.find("the path has 30 frames, 0:30): nothing to render"), std::string::npos)
          << r.output;
    }
  }
  const auto a = folder(one), b = folder(shards);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.size(), 30u * 4 + 2);  // png, exr, fields, sidecar per frame; frames.json, fields.pvd
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name << " differs";
  }
}

TEST_F(FlyCli, KilledRunResumesAndEndsIdentical) {
  write_text(dir / "long.json", R"({
    "format_version": 1,
    "worldline": {"type": "hyperbolic", "start_m": [0.4, 0.5, -1.5], "direction": [0, 0, 1],
                  "acceleration_m_s2": 3e16},
    "camera": {"orientation": "look_at", "look_at_m": [0.5, 0.3, 1]},
    "frames": {"count": 300, "duration_s": 5e-9}
  })");
  const std::string args =
      solution() + " " + (dir / "long.json").string() + " --size 8x6 -q --threads 1 -o ";
  const fs::path killed = dir / "killed", reference = dir / "reference";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string out = killed.string();
    execl(RELRAD_BINARY, RELRAD_BINARY, "fly", solution().c_str(), (dir / "long.json").c_str(),
          "--size", "8x6", "-q", "--threads", "1", "-o", out.c_str(), (char*)nullptr);
    _exit(127);
  }
  // Kill it once a few frames are complete (or after 60 s at most).
  for (int i = 0; i < 6000 && !fs::exists(killed / "frame_000005.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it could be killed";
  EXPECT_FALSE(fs::exists(killed / "frames.json"));
  const CliRun resumed = relrad("fly " + args + killed.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  const CliRun whole = relrad("fly " + args + reference.string());
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  const auto a = folder(reference), b = folder(killed);
  EXPECT_EQ(a.size(), 300u * 2 + 1);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) EXPECT_TRUE(b.count(name) && b.at(name) == bytes) << name;
}

TEST_F(FlyCli, RerunWithOtherSettingsRefusesToMixFrames) {
  const fs::path out = dir / "settings";
  const std::string run = "fly " + solution() + " " + path() + " -o " + out.string() + " -q";
  ASSERT_EQ(relrad(run + " --size 16x12 --frames 0:3").exit_code, 0);
  const std::string first = read_bytes(out / "frame_000001.png");
  // The same settings resume (other threads and shard bounds do not matter) ...
  const CliRun same = relrad(run + " --size 16x12 --frames 0:4 --threads 1");
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_TRUE(read_bytes(out / "frame_000001.png") == first);
  // ... other settings stop before writing anything, naming the frames that do not match.
  for (const std::string other : {" --size 16x12 --spp 2", " --size 16x10", " --size 16x12 --mode doppler"}) {
    const CliRun r = relrad(run + other + " --frames 0:4");
    EXPECT_EQ(r.exit_code, 1) << other << "\n" << r.output;
    EXPECT_NE(r.output.find("frame_000000.json"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("another solution, path or options"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "frame_000004.png")) << other;
  }
  EXPECT_TRUE(read_bytes(out / "frame_000001.png") == first);
}

TEST_F(FlyCli, Mp4HoldsEveryFrameWhenFfmpegIsInstalled) {
  if (shell("command -v ffmpeg && command -v ffprobe").exit_code != 0)
    GTEST_SKIP() << "ffmpeg is not installed (.ci/setup installs it)";
  const fs::path out = dir / "movie";
  const CliRun r = relrad("fly " + solution() + " " + path() + " -o " + out.string() +
                          " --size 18x12 --mp4 --fps 10 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(out / "fly.mp4")) << r.output;
  // The container must hold the 30 frames at the requested size and rate.
  const CliRun probe = shell(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=width,height,nb_read_frames,r_frame_rate,codec_name -of json " +
      (out / "fly.mp4").string());
  ASSERT_EQ(probe.exit_code, 0) << probe.output;
  const json stream = json::parse(probe.output)["streams"][0];
  EXPECT_EQ(stream["codec_name"], "h264");
  EXPECT_EQ(stream["width"], 18);
  EXPECT_EQ(stream["height"], 12);
  EXPECT_EQ(stream["nb_read_frames"], "30");
  EXPECT_EQ(stream["r_frame_rate"], "10/1");
  for (const auto& e : fs::directory_iterator(out))  // no temporary left behind
    EXPECT_EQ(e.path().filename().string().find("relrad-tmp"), std::string::npos) << e.path();
}

TEST_F(FlyCli, FasterThanLightKeyframeIsAnInputError) {
  write_text(dir / "bad.json", R"({
    "format_version": 1,
    "worldline": {"type": "keyframes", "keyframes": [
      {"time_s": 0, "position_m": [0, 0, 0]}, {"time_s": 1e-9, "position_m": [0, 0, 0.4]}]},
    "frames": {"count": 2}
  })");
  const CliRun r = relrad("fly " + solution() + " " + (dir / "bad.json").string() + " -o " +
                          (dir / "bad_out").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("bad.json:/worldline/keyframes/1/position_m"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(">= 1"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace relrad
