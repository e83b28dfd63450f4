// Every scene under tests/scenes/bad/ states the diagnostics it must produce in comment lines
// "// expect: Error: FILE:PLACE: MESSAGE" (FILE is the file name only). Loading must fail with
// exactly those errors, all in one run, and without crashing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "io/formats/scene/scene_reader.hpp"

namespace relrad {
namespace {

const std::filesystem::path bad_dir = std::filesystem::path(RELRAD_SOURCE_DIR) / "tests/scenes/bad";

std::vector<std::string> expectations(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  const std::string tag = "// expect: ";
  for (std::string line; std::getline(in, line);)
    if (line.starts_with(tag)) out.push_back(line.substr(tag.size()));
  return out;
}

std::string with_file_name(const Diagnostic& d) {
  Diagnostic copy = d;
  copy.file = std::filesystem::path(d.file).filename().string();
  return copy.format();
}

std::vector<std::filesystem::path> bad_scenes() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(bad_dir))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

class BadScene : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(BadScene, ReportsExactlyTheExpectedErrors) {
  const auto expected = expectations(GetParam());
  ASSERT_FALSE(expected.empty()) << GetParam() << " states no expectations";
  Diagnostics diagnostics;
  try {
    load_scene(GetParam(), diagnostics);
    FAIL() << "loaded without error";
  } catch (const InputError& e) {
    std::vector<std::string> errors;
    for (const Diagnostic& d : e.diagnostics().all())
      if (d.severity == Diagnostic::Severity::Error) errors.push_back(with_file_name(d));
    for (const std::string& x : expected)
      EXPECT_NE(std::find(errors.begin(), errors.end(), x), errors.end()) << "missing: " << x;
    std::string all;
    for (const std::string& x : errors) all += x + "\n";
    EXPECT_EQ(errors.size(), expected.size()) << all;
    EXPECT_EQ(e.diagnostics().error_count(), diagnostics.error_count());
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, BadScene, testing::ValuesIn(bad_scenes()),
                         [](const auto& info) { return info.param.stem().string(); });

TEST(BadScene, BinaryGarbageIsASyntaxErrorWithPrintableMessage) {
  Diagnostics diagnostics;
  EXPECT_THROW(load_scene(bad_dir / "binary/not_json.json", diagnostics), InputError);
  ASSERT_EQ(diagnostics.error_count(), 1);
  const Diagnostic& d = diagnostics.all()[0];
  EXPECT_EQ(d.place, "1:1");
  EXPECT_TRUE(d.message.starts_with("JSON syntax error")) << d.message;
  for (unsigned char c : d.message) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << d.message;
}

TEST(BadScene, MissingSceneFile) {
  Diagnostics diagnostics;
  EXPECT_THROW(load_scene(bad_dir / "no_such_scene.json", diagnostics), InputError);
  ASSERT_EQ(diagnostics.error_count(), 1);
  EXPECT_EQ(diagnostics.all()[0].message, "cannot open scene file: it does not exist");
}

TEST(BadScene, ScenesFromTextThatAreNotObjects) {
  for (const char* text : {"", "[]", "42", "null", "{\"format_version\": 1}"}) {
    Diagnostics diagnostics;
    EXPECT_THROW(load_scene_text(text, "t.json", ".", diagnostics), InputError) << text;
    EXPECT_GE(diagnostics.error_count(), 1) << text;
  }
}

}  // namespace
}  // namespace relrad
