// The progress bar (io/cli/progress.hpp): one monotone fraction over a command's phases, and
// `relrad solve` on a terminal showing it from meshing to writing.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "io/cli/progress.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

TEST(ProgressBar, PhasesOfAPlanAddUpToOneMonotoneFraction) {
  // A solve's shape: two link passes, each "form factors" then "solve"; the second pass's
  // form factors restart at 0, which a per-phase bar shows as going back from 90% to 10%.
  ProgressBar bar(true, {{"meshing", 1}, {"form factors", 1}, {"solve", 1}, {"form factors", 4},
                         {"solve", 1}, {"writing", 2}});
  std::vector<double> seen;
  const auto report = [&](const char* phase, std::vector<double> fractions) {
    for (double f : fractions) {
      bar.update(phase, f);
      seen.push_back(bar.overall());
    }
  };
  report("meshing", {0, 0.5, 1});
  EXPECT_DOUBLE_EQ(bar.overall(), 0.1);
  report("form factors", {0.1, 0.9});
  report("solve", {0.5, 1});
  EXPECT_DOUBLE_EQ(bar.overall(), 0.3);
  report("form factors", {0.1, 0.5, 1.0});
  EXPECT_DOUBLE_EQ(bar.overall(), 0.7);
  report("not planned", {0.3});  // keeps the bar where it is
  EXPECT_DOUBLE_EQ(bar.overall(), 0.7);
  // "solve" skipped: writing starts after it, at 0.8.
  report("writing", {0, 1});
  EXPECT_DOUBLE_EQ(bar.overall(), 1.0);
  for (size_t k = 1; k < seen.size(); ++k) EXPECT_GE(seen[k], seen[k - 1]) << k;
  // A fraction that goes back within a phase does not move the bar back either.
  ProgressBar again(true, {{"render", 1}});
  again.update("render", 0.6);
  again.update("render", 0.2);
  EXPECT_DOUBLE_EQ(again.overall(), 0.6);
}

TEST(ProgressBar, ReplanSpreadsTheNewStepsOverWhatIsLeft) {
  // The solve's bar starts before the scene's own rounds are known: meshing, then one round.
  ProgressBar bar(true, {{"meshing", 1}, {"form factors", 3}});
  bar.update("meshing", 1.0);
  EXPECT_DOUBLE_EQ(bar.overall(), 0.25);
  bar.replan({{"round 1: form factors", 1}, {"round 2: form factors", 2}});
  bar.update("round 1: form factors", 1.0);
  EXPECT_DOUBLE_EQ(bar.overall(), 0.5);
  bar.update("round 2: form factors", 0.5);
  EXPECT_DOUBLE_EQ(bar.overall(), 0.75);
  bar.update("round 2: form factors", 1.0);
  EXPECT_DOUBLE_EQ(bar.overall(), 1.0);
  bar.update("form factors", 0.5);  // the old plan's step is gone: the bar stays
  EXPECT_DOUBLE_EQ(bar.overall(), 1.0);
}

TEST(ProgressBar, SolveOnATerminalShowsOneRisingBarFromMeshingToWriting) {
  // script(1) gives relrad a terminal; the bar's redraws are separated by carriage returns.
  namespace fs = std::filesystem;
  const fs::path out = fs::path(testing::TempDir()) / "progress_solve.vtp";
  const robust::CliRun r = robust::run_command(
      "script -qec '" RELRAD_BINARY " solve " RELRAD_SOURCE_DIR
      "/examples/cornell_box/cornell_box.json -o " + out.string() + " --refine-rounds 1' /dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::regex draw(R"(\r\x1b\[K(\S[^\[]*?) +\[[#.]+\] +([0-9.]+)%)");
  std::vector<std::string> phases;
  double last = -1.0;
  int draws = 0;
  for (std::sregex_iterator it(r.output.begin(), r.output.end(), draw), end; it != end; ++it) {
    const double percent = std::stod((*it)[2]);
    EXPECT_GE(percent, last) << "the bar went back at " << (*it)[1];
    last = percent;
    ++draws;
    if (phases.empty() || phases.back() != (*it)[1]) phases.push_back((*it)[1]);
  }
  ASSERT_GT(draws, 5) << r.output;
  EXPECT_EQ(phases.front(), "meshing");
  EXPECT_EQ(phases.back(), "writing");
  EXPECT_DOUBLE_EQ(last, 100.0);
  fs::remove(out);
}

}  // namespace
}  // namespace relrad
