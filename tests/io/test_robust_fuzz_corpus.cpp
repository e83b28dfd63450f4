// Replays every input of the fuzz corpora (tests/fuzz/corpus/<target>/) through the functions
// the fuzz targets call, in the normal test suite: each input that once crashed or hung a reader
// (files named regression-*) stays a regression test, and every seed must be handled (a result
// or an InputError, never a crash or another exception).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "io/formats/mesh/mesh_reader.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "test_robust_support.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace relrad {
namespace {

using namespace robust;

const fs::path corpus = fs::path(RELRAD_SOURCE_DIR) / "tests/fuzz/corpus";

std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(corpus / target))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzCorpus, SceneInputsGiveASceneOrAnInputError) {
  for (const fs::path& file : inputs("scene")) {
    SCOPED_TRACE(file.string());
    Diagnostics diagnostics;
    try {
      load_scene_text(read_bytes(file), "fuzz.json", fs::path(RELRAD_SOURCE_DIR) / "tests/scenes/bad",
                      diagnostics, fuzz_scene_limits());
    } catch (const InputError&) {
      EXPECT_TRUE(diagnostics.has_errors());
    }
  }
}

// As fuzz_observer_path: each input read as an observer file and as a path file. The seeds named
// observer_*/path_* are valid as that format unless their name says what is wrong with them;
// regression-* inputs are valid as neither.
TEST(FuzzCorpus, ObserverAndPathInputsGiveAResultOrAnInputError) {
  int valid_paths = 0;
  for (const fs::path& file : inputs("observer_path")) {
    SCOPED_TRACE(file.string());
    const int valid = read_observer_and_path(read_bytes(file));
    if (file.filename().string().starts_with("regression-")) {
      EXPECT_EQ(valid, 0);
    }
    valid_paths += file.filename() == "path_uniform.json" && valid >= 1;
  }
  EXPECT_EQ(valid_paths, 1);
}

// As fuzz_mesh: the first byte picks the format, the rest is the file.
TEST(FuzzCorpus, MeshInputsGivePartsOrDiagnostics) {
  const TempFolder folder("fuzz-mesh");
  const auto& formats = supported_mesh_extensions();
  for (const fs::path& file : inputs("mesh")) {
    SCOPED_TRACE(file.string());
    const std::string bytes = read_bytes(file);
    ASSERT_FALSE(bytes.empty());
    const std::string ext = formats[static_cast<unsigned char>(bytes[0]) % formats.size()];
    const fs::path mesh = folder.path / ("input" + ext);
    write_bytes(mesh, bytes.substr(1));
    Diagnostics diagnostics;
    const auto parts = read_mesh_file(mesh, "input" + ext, diagnostics);
    EXPECT_TRUE(!parts.empty() || diagnostics.has_errors());
    if (file.filename().string().starts_with("regression-")) {
      EXPECT_TRUE(diagnostics.has_errors());
    }
  }
}

TEST(FuzzCorpus, SolutionInputsGiveASolutionOrAnInputError) {
  for (const fs::path& file : inputs("solution")) {
    SCOPED_TRACE(file.string());
    try {
      read_solution(file);
      EXPECT_FALSE(file.filename().string().starts_with("regression-"));
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  }
}

// A regression input of fuzz_solution: read_solution must refuse it with an InputError that
// names the file and says what is wrong (`fragment`).
void expect_refused(const std::string& name, const std::string& fragment) {
  const fs::path file = corpus / "solution" / name;
  try {
    read_solution(file);
    FAIL() << name << " read without error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << message;
  }
}

// fuzz_solution: a <DataArray type="Float65"> made VTK 9.1 dereference a null array.
TEST(FuzzCorpus, UnknownArrayTypeIsCorruptionNotACrash) {
  expect_refused("regression-unknown-array-type.vtp", "unknown type \"Float65\"");
}

// fuzz_solution: a "<DataArr apetyy=...>" element in FieldData made VTK 9.1 dereference the
// null array it made of it; the nesting of the XML part is now checked element by element.
TEST(FuzzCorpus, UnexpectedElementIsCorruptionNotACrash) {
  expect_refused("regression-unknown-element.vtp", "unexpected element <DataArr> in <FieldData>");
}

// fuzz_solution: field-data String arrays not matching their appended data (a String array of
// 1 tuple over 8 NUL bytes) made VTK 9.1's vtkXMLReader::ReadArrayValues overrun a heap buffer
// (relrad probe/view: SIGSEGV). check_solution_file now counts each String array's values.
TEST(FuzzCorpus, StringArrayMismatchIsAnInputErrorNotACrash) {
  expect_refused("regression-string-array-overflow.vtp", "does not hold the 1 values it declares");
}

// fuzz_solution: a control byte (0x1a) between <AppendedData encoding="raw"> and its '_' made
// VTK 9.1 take it as the data's first byte, shifting every offset against what the checks had
// measured: it read a block table of 12 TB (an allocation ASan refuses; std::bad_alloc or the
// OOM killer without it).
TEST(FuzzCorpus, AppendedDataNotStartingWithItsMarkerIsCorruption) {
  expect_refused("regression-appended-data-start.vtp", "does not start with '_'");
}

// The good seed with one declared count changed (same length, so every offset stays valid):
// each array's appended data must hold exactly the values its element declares.
void expect_count_mismatch(const std::string& from, const std::string& to, const std::string& array) {
  const TempFolder folder("fuzz-count");
  std::string bytes = read_bytes(corpus / "solution/sphere_40_patches.vtp");
  const std::size_t at = bytes.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  ASSERT_EQ(from.size(), to.size());
  bytes.replace(at, from.size(), to);
  const fs::path file = folder.path / "tampered.vtp";
  write_bytes(file, bytes);
  try {
    read_solution(file);
    FAIL() << "read without error: " << to;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("\"" + array + "\" does not hold"), std::string::npos) << message;
  }
}

TEST(FuzzCorpus, DeclaredCountsMustMatchAppendedData) {
  // A String array declaring one value more than its NUL-terminated values.
  expect_count_mismatch("Name=\"units\" NumberOfTuples=\"24\"", "Name=\"units\" NumberOfTuples=\"25\"", "units");
  // One value fewer than stored: VTK would read it silently, relrad refuses the mismatch.
  expect_count_mismatch("Name=\"units\" NumberOfTuples=\"24\"", "Name=\"units\" NumberOfTuples=\"23\"", "units");
  // A Float64 field array (5 stored values).
  expect_count_mismatch("Name=\"bin_edges_nm\" NumberOfTuples=\"5\"", "Name=\"bin_edges_nm\" NumberOfTuples=\"6\"",
                        "bin_edges_nm");
  // Cell data sized from <Piece NumberOfPolys>: 20 cells stored.
  expect_count_mismatch("NumberOfPolys=\"20\"", "NumberOfPolys=\"21\"", "radiosity");
}

}  // namespace
}  // namespace relrad
