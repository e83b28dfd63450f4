// Determinism through the CLI: `solve` and `view` write bitwise-identical files across runs and
// across 1, 2 and 8 threads with the same seed (issue 7). The solver and renderer promise it
// (counter-based random streams, fixed-order reductions); the files must not add anything that
// varies (timings, thread counts).
#include <gtest/gtest.h>

#include "io/formats/solution/solution_file.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

using namespace robust;

TEST(Determinism, SolveAndViewFilesAreIdenticalForAnyThreadCount) {
  const TempFolder folder("determinism");
  const fs::path& dir = folder.path;
  // Big enough that every thread gets work in the link and gathering loops.
  write_bytes(dir / "scene.json", sphere_scene(1500, 16));
  const std::string scene = (dir / "scene.json").string();
  auto solve = [&](int threads, const std::string& name) {
    const CliRun r = run_relrad("solve -q " + scene + " --seed 7 --threads " +
                                std::to_string(threads) + " -o " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_bytes(dir / name);
  };
  const std::string reference = solve(1, "t1.vtp");
  ASSERT_FALSE(reference.empty());
  EXPECT_TRUE(solve(1, "t1_again.vtp") == reference) << "two runs with 1 thread differ";
  EXPECT_TRUE(solve(2, "t2.vtp") == reference) << "2 threads differ from 1";
  EXPECT_TRUE(solve(8, "t8.vtp") == reference) << "8 threads differ from 1";

  // A moving observer with several samples per pixel, spectral channels and a PNG with
  // automatic exposure: every path of the renderer that could depend on scheduling.
  auto view = [&](int threads, const std::string& stem) {
    const CliRun r = run_relrad("view -q " + (dir / "t1.vtp").string() + " --position 0,0,0.3" +
                                " --beta 0.3,0.2,0 --forward 1,0.2,0 --size 48x32 --spp 3" +
                                " --seed 11 --wavelengths 500,600 --threads " +
                                std::to_string(threads) + " -o " + (dir / (stem + ".exr")).string() +
                                " -o " + (dir / (stem + ".png")).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_bytes(dir / (stem + ".exr")) + "|" + read_bytes(dir / (stem + ".png"));
  };
  const std::string image = view(1, "v1");
  ASSERT_GT(image.size(), 1u);
  EXPECT_TRUE(view(1, "v1_again") == image) << "two views with 1 thread differ";
  EXPECT_TRUE(view(2, "v2") == image) << "2 threads differ from 1";
  EXPECT_TRUE(view(8, "v8") == image) << "8 threads differ from 1";
}

// By default the file stores 0 for what varies between runs; --record-run keeps the measures.
TEST(Determinism, RunMeasuresAreStoredOnlyWithRecordRun) {
  const TempFolder folder("record-run");
  write_bytes(folder.path / "scene.json", sphere_scene(200, 4));
  const std::string solve = "solve -q " + (folder.path / "scene.json").string() + " --threads 2 -o ";
  ASSERT_EQ(run_relrad(solve + (folder.path / "plain.vtp").string()).exit_code, 0);
  ASSERT_EQ(run_relrad(solve + (folder.path / "recorded.vtp").string() + " --record-run").exit_code, 0);
  const SolverReport plain = read_solution(folder.path / "plain.vtp").report;
  const SolverReport recorded = read_solution(folder.path / "recorded.vtp").report;
  EXPECT_EQ(plain.threads, 0);
  EXPECT_EQ(plain.total_seconds, 0.0);
  EXPECT_EQ(plain.peak_memory_mb, 0.0);
  EXPECT_EQ(recorded.threads, 2);
  EXPECT_GT(recorded.total_seconds, 0.0);
  EXPECT_EQ(plain.iterations, recorded.iterations);
}

}  // namespace
}  // namespace relrad
