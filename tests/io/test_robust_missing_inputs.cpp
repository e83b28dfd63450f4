// A missing input file is a bad input, not a command-line usage error: exit code 1 and a message
// naming the file and saying it does not exist (CLI11's ExistingFile check would exit 2), and no
// output is written.
#include <gtest/gtest.h>

#include <string>

#include "test_robust_support.hpp"

namespace relrad {
namespace {

using namespace robust;

void expect_missing_input(const CliRun& run, const fs::path& missing, const fs::path& folder) {
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(missing.string()), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("does not exist"), std::string::npos) << run.output;
  EXPECT_TRUE(snapshot(folder).empty()) << names(snapshot(folder));
}

TEST(MissingInputs, ViewWithoutSolutionFileExitsOne) {
  const TempFolder folder("missing-view");
  const fs::path missing = folder.path / "no_such_solution.vtp";
  expect_missing_input(run_relrad("view -q " + missing.string() + " -o " +
                                  (folder.path / "image.exr").string()),
                       missing, folder.path);
}

TEST(MissingInputs, ProbeWithoutSolutionFileExitsOne) {
  const TempFolder folder("missing-probe");
  const fs::path missing = folder.path / "no_such_solution.vtp";
  expect_missing_input(run_relrad("probe " + missing.string() + " --direction 1,0,0"), missing,
                       folder.path);
}

}  // namespace
}  // namespace relrad
