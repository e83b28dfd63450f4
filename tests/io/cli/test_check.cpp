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
  for (const char* part : {"Patches: ", "total area ", "Wavelength grid: 64 log-spaced bins",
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

}  // namespace
}  // namespace relrad
