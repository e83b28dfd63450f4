// read_input_file (issue 13, class 3): every input a regular file of bounded size, read without
// blocking; a FIFO, a device, a folder, a symlink loop or a file over the limit is an error
// naming the file. And the JSON nesting cap of parse_json_text.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include "io/formats/json/json_checks.hpp"
#include "io/guards/input_file.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

using namespace robust;

/// read_input_file's single error for file, or "" if it read the file.
std::string problem(const fs::path& file, std::uint64_t max_bytes = 1000) {
  Diagnostics d;
  if (read_input_file(file, file.string(), max_bytes, "test file", d)) return "";
  EXPECT_EQ(d.error_count(), 1);
  return d.all().empty() ? "?" : d.all()[0].format();
}

TEST(InputFile, OnlyBoundedRegularFilesAreRead) {
  const TempFolder folder("input-file");
  const fs::path& dir = folder.path;
  write_bytes(dir / "small.json", "{}");
  write_bytes(dir / "large.json", std::string(1001, ' '));
  // No writer ever opens the FIFO: a blocking open would hang this test.
  ASSERT_EQ(::mkfifo((dir / "pipe.json").c_str(), 0644), 0);
  fs::create_directory(dir / "folder.json");
  fs::create_symlink("loop.json", dir / "loop.json");
  fs::create_symlink("/dev/zero", dir / "zero.json");
  const std::pair<fs::path, std::string> cases[] = {
      {dir / "large.json", "it is 1001 bytes, more than the 1 kB relrad reads for a test file"},
      {dir / "pipe.json", "it is a FIFO (named pipe), not a regular file"},
      {dir / "folder.json", "it is a folder, not a regular file"},
      {dir / "loop.json", "it is a symlink loop"},
      {dir / "zero.json", "it is a character device, not a regular file"},
      {"/dev/zero", "it is a character device, not a regular file"},
      {dir / "none.json", "it does not exist"}};
  for (const auto& [file, words] : cases) {
    SCOPED_TRACE(file.string());
    const std::string message = problem(file);
    EXPECT_NE(message.find("Error: " + file.string() + ": cannot open test file: " + words),
              std::string::npos)
        << message;
    EXPECT_FALSE(input_file_problem(file, 1000, "test file").empty());
  }
  EXPECT_EQ(problem(dir / "small.json"), "");
  EXPECT_EQ(input_file_problem(dir / "small.json", 1000, "test file"), "");
  // The limit is inclusive: 1000 bytes of 1000 read.
  write_bytes(dir / "exact.json", std::string(1000, ' '));
  EXPECT_EQ(problem(dir / "exact.json"), "");
  // Files named inside a scene: the missing file is explained, the others described.
  EXPECT_EQ(named_file_problem("does not exist"),
            "no such file (paths are relative to the scene file's folder)");
  EXPECT_EQ(named_file_problem("is a folder, not a regular file"), "it is a folder, not a regular file");
}

/// Text of depth levels of arrays (inside the root object at depth 1).
std::string nested(int levels) {
  return "{\"x\": " + std::string(levels - 1, '[') + std::string(levels - 1, ']') + "}";
}

TEST(JsonDepth, NestingPastTheCapIsRefusedWhereItStarts) {
  Diagnostics ok;
  EXPECT_TRUE(parse_json_text(nested(max_json_depth), "ok.json", ok).has_value());
  EXPECT_FALSE(ok.has_errors());
  for (const int levels : {max_json_depth + 1, 100000}) {
    SCOPED_TRACE(levels);
    Diagnostics d;
    EXPECT_FALSE(parse_json_text(nested(levels), "deep.json", d).has_value());
    ASSERT_EQ(d.error_count(), 1);
    // The bracket that opens level 65: the root '{' is 1, "{\"x\": " is 6 characters.
    EXPECT_EQ(d.all()[0].place, "1:" + std::to_string(6 + max_json_depth));
    EXPECT_NE(d.all()[0].message.find("nested deeper than 64 levels"), std::string::npos);
  }
  // Objects count as arrays do, and comments do not hide the place.
  std::string objects = "// comment\n";
  for (int i = 0; i <= max_json_depth; ++i) objects += "{\"a\":";
  Diagnostics d;
  EXPECT_FALSE(parse_json_text(objects, "objects.json", d).has_value());
  ASSERT_EQ(d.error_count(), 1);
  EXPECT_EQ(d.all()[0].place, "2:" + std::to_string(5 * max_json_depth + 1));
}

}  // namespace
}  // namespace relrad
