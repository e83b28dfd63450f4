// `relrad check` as a user runs it: exit codes and what it prints.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace relrad {
namespace {

struct CliRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

CliRun run(const std::string& arguments) {
  const std::string command = std::string(RELRAD_BINARY) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

const std::string source = RELRAD_SOURCE_DIR;

int count(const std::string& text, const std::string& word) {
  int n = 0;
  for (auto at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

TEST(CheckCommand, ValidSceneExitsZeroWithSummary) {
  const CliRun r = run("check " + source + "/examples/cornell_box/cornell_box.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* part : {"Patches: ", "total area ", "Wavelength grid: 191 log-spaced bins",
                           "observers up to beta = 0.9000", "Meshing: edges", "Materials: 4",
                           "extend=clamp", "extend=zero", "Warnings: 4", "OK: the scene is valid"})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << "\n" << r.output;
  EXPECT_EQ(count(r.output, "Error:"), 0);
}

TEST(CheckCommand, BadSceneExitsOneAndPrintsEveryError) {
  const CliRun r = run("check " + source + "/tests/scenes/bad/values.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count(r.output, "Error: "), 12) << r.output;  // the 12 expectations in values.json
  EXPECT_NE(r.output.find("values.json:/materials/cold/emission/temperature_k: must be > 0, got -5"),
            std::string::npos);
}

TEST(CheckCommand, MissingArgumentIsAUsageError) {
  EXPECT_EQ(run("check").exit_code, 2);
  EXPECT_EQ(run("check " + source + "/no/such/scene.json").exit_code, 1);
}

/// Writes a scene (JSON text) to a temporary file and returns `relrad check` of it.
CliRun check_text(const std::string& name, const std::string& scene) {
  const std::string file = testing::TempDir() + "/" + name + ".json";
  FILE* out = std::fopen(file.c_str(), "w");
  std::fputs(scene.c_str(), out);
  std::fclose(out);
  return run("check -q " + file);
}

/// A 3 m room of five walls (floor, ceiling, three sides, each facing in) with a ceiling lamp,
/// and a 3 x 3 m window closing the side x = 0, its u, v given: u x v = +x faces the room, -x
/// faces out.
std::string room_with_window(const std::string& u, const std::string& v) {
  return R"({"format_version": 1, "meshing": {"patch_size": 0.5},
    "materials": {"wall": {"reflectance": 0.5}, "glass": {"reflectance": 0.1},
                  "lamp": {"reflectance": 0.5, "emission": {"type": "blackbody", "temperature_k": 3000}}},
    "shapes": [{"type": "rectangle", "name": "floor", "corner": [0, 0, 0], "u": [0, 0, 3], "v": [3, 0, 0], "material": "wall"},
               {"type": "rectangle", "name": "ceiling", "corner": [0, 3, 0], "u": [3, 0, 0], "v": [0, 0, 3], "material": "wall"},
               {"type": "rectangle", "name": "front", "corner": [0, 0, 0], "u": [3, 0, 0], "v": [0, 3, 0], "material": "wall"},
               {"type": "rectangle", "name": "back", "corner": [0, 0, 3], "u": [0, 3, 0], "v": [3, 0, 0], "material": "wall"},
               {"type": "rectangle", "name": "side", "corner": [3, 0, 0], "u": [0, 0, 3], "v": [0, 3, 0], "material": "wall"},
               {"type": "rectangle", "name": "lamp", "corner": [1, 2.99, 1], "u": [1, 0, 0], "v": [0, 0, 1], "material": "lamp"},
               {"type": "rectangle", "name": "window", "corner": [0, 0, 0], "u": )" + u +
         R"(, "v": )" + v + R"(, "material": "glass"}]})";
}

TEST(CheckCommand, WarnsOfASurfaceFacingAwayFromTheScene) {
  // u x v = (0,0,3) x (0,3,0) = -x: the window faces out of the room, renders black.
  const CliRun out = check_text("window_out", room_with_window("[0, 0, 3]", "[0, 3, 0]"));
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("/shapes/6: surface \"window\" faces away from every other surface"),
            std::string::npos) << out.output;
  EXPECT_NE(out.output.find("is seen only from behind"), std::string::npos) << out.output;
  // Turned around (u and v swapped), it faces the room: no warning about it.
  const CliRun in = check_text("window_in", room_with_window("[0, 3, 0]", "[0, 0, 3]"));
  EXPECT_EQ(in.exit_code, 0) << in.output;
  EXPECT_EQ(in.output.find("faces away"), std::string::npos) << in.output;
  EXPECT_EQ(in.output.find("leaves the scene"), std::string::npos) << in.output;
}

TEST(CheckCommand, WarnsOfAnEmitterWhoseLightEscapes) {
  // A floor and a lamp above it: facing up (u x v = +y), all its light leaves the scene.
  const auto scene = [](const char* u, const char* v) {
    return std::string(R"({"format_version": 1, "meshing": {"patch_size": 0.5},
      "materials": {"floor": {"reflectance": 0.5},
                    "lamp": {"reflectance": 0.5, "emission": {"type": "blackbody", "temperature_k": 3000}}},
      "shapes": [{"type": "rectangle", "name": "floor", "corner": [0, 0, 0], "u": [0, 0, 4], "v": [4, 0, 0], "material": "floor"},
                 {"type": "rectangle", "name": "lamp", "corner": [1.5, 2, 1.5], "u": )") +
           u + R"(, "v": )" + v + R"(, "material": "lamp"}]})";
  };
  const CliRun up = check_text("lamp_up", scene("[0, 0, 1]", "[1, 0, 0]"));
  EXPECT_EQ(up.exit_code, 0) << up.output;
  EXPECT_NE(up.output.find("surface \"lamp\" faces away from every other surface"),
            std::string::npos) << up.output;
  EXPECT_NE(up.output.find("lights nothing"), std::string::npos) << up.output;
  // Facing down it lights the floor; the floor itself faces up into the open but sees the
  // lamp's front, so neither is warned of.
  const CliRun down = check_text("lamp_down", scene("[1, 0, 0]", "[0, 0, 1]"));
  EXPECT_EQ(down.exit_code, 0) << down.output;
  EXPECT_EQ(down.output.find("faces away"), std::string::npos) << down.output;
  EXPECT_EQ(down.output.find("leaves the scene"), std::string::npos) << down.output;
}

}  // namespace
}  // namespace relrad
