// Faults around output files, through the relrad binary (issue 13, classes 5 and 6): a full
// disk is reported as "No space left on device" with the file's name by every writer, and a
// command with several outputs then leaves none of them; temporaries that killed runs left are
// removed by the next run writing into their folder.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include "io/guards/atomic_file.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

using namespace robust;

/// A small solution in folder (solve of a 300-patch sphere with 8 bins).
void solve_small(const fs::path& folder) {
  write_bytes(folder / "scene.json", sphere_scene(300, 8));
  const CliRun r = run_relrad("solve -q " + (folder / "scene.json").string() + " -o " +
                              (folder / "solution.vtp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

/// Runs the shell command with a tmpfs of size_kb mounted at mount point (a private mount
/// namespace: unshare -m, which needs root); nullopt where that is not allowed.
std::optional<CliRun> on_small_disk(const fs::path& mount, int size_kb, const std::string& command) {
  fs::create_directories(mount);
  const CliRun probe = run_command("unshare -m sh -c 'mount -t tmpfs -o size=" +
                                   std::to_string(size_kb) + "k tmpfs " + mount.string() + "'");
  if (probe.exit_code != 0) return std::nullopt;
  return run_command("unshare -m sh -c 'mount -t tmpfs -o size=" + std::to_string(size_kb) +
                     "k tmpfs " + mount.string() + " && " + command +
                     "; echo exit=$?; ls -A " + mount.string() + "'");
}

// Every writer (VTK for solutions and fields, OpenImageIO for images, the JSON sidecars) says
// "No space left on device" and names the file; nothing is left on the disk.
TEST(FullDisk, EveryWriterSaysNoSpaceAndNamesTheFile) {
  const TempFolder folder("full-disk");
  solve_small(folder.path);
  const fs::path disk = folder.path / "disk";
  const std::string binary = RELRAD_BINARY;
  const std::string scene = (folder.path / "scene.json").string();
  const std::string solution = (folder.path / "solution.vtp").string();
  write_bytes(folder.path / "p.json", R"({"format_version": 1, "worldline": {"type": "uniform",
      "start_m": [0, 0, 0.5], "beta": [0, 0, 0.1]}, "frames": {"count": 2, "duration_s": 1e-9}})");
  // The solution is about 60 kB, the EXR of 256x256 about 1.8 MB: 40 kB holds neither.
  const std::pair<std::string, std::string> commands[] = {
      {"solve -q " + scene + " -o " + (disk / "out.vtp").string(), (disk / "out.vtp").string()},
      {"view -q " + solution + " --size 256x256 -o " + (disk / "a.exr").string(), (disk / "a.exr").string()},
      {"view -q " + solution + " --size 256x256 -o " + (disk / "a.png").string() + " -o " +
           (disk / "b.exr").string(), (disk / "b.exr").string()},
      {"fly -q --size 256x256 --exr " + solution + " " + (folder.path / "p.json").string() + " -o " +
           (disk / "fly").string(), "frame_00000"}};
  for (const auto& [command, named] : commands) {
    SCOPED_TRACE(command);
    const auto r = on_small_disk(disk, 40, binary + " " + command);
    if (!r) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root and unshare)";
    EXPECT_NE(r->output.find("exit=1"), std::string::npos) << r->output;
    EXPECT_NE(r->output.find("No space left on device"), std::string::npos) << r->output;
    EXPECT_NE(r->output.find(named), std::string::npos) << r->output;
    EXPECT_EQ(r->output.find("vtkXMLPolyDataWriter"), std::string::npos) << r->output;
    EXPECT_EQ(r->output.find("relrad-tmp"), std::string::npos) << r->output;  // ls -A: none left
    // view with two outputs: the PNG (a few kB) fitted, the EXR did not, so neither was kept.
    EXPECT_EQ(r->output.find("a.png\n"), std::string::npos) << r->output;
  }
}

// Inputs over their limit are refused by size before a byte is read (the issue's 1 GB CSV ended
// in "std::bad_alloc" naming no file). Sparse files: they take no disk space.
TEST(InputLimits, OversizedCsvAndMeshAreRefusedNamingTheFileAndTheLimit) {
  const TempFolder folder("input-limits");
  const fs::path& dir = folder.path;
  fs::resize_file((write_bytes(dir / "huge.csv", "nm,v\n"), dir / "huge.csv"), std::uintmax_t{1} << 30);
  fs::resize_file((write_bytes(dir / "huge.obj", "v 0 0 0\n"), dir / "huge.obj"), std::uintmax_t{3} << 30);
  fs::resize_file((write_bytes(dir / "huge.json", "{"), dir / "huge.json"), std::uintmax_t{100} << 20);
  write_bytes(dir / "scene.json", R"({"format_version": 1,
      "spectra": {"s": {"type": "tabulated", "file": "huge.csv", "column": "v", "extend": "clamp"}},
      "materials": {"m": {"reflectance": "s", "emission": 1}},
      "shapes": [{"type": "mesh", "file": "huge.obj", "material": "m"}]})");
  const CliRun r = run_relrad("check " + (dir / "scene.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("/spectra/s/file: cannot open spectrum file \"huge.csv\": it is 1.07 GB, "
                          "more than the 67.1 MB relrad reads for a spectrum file"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("/shapes/0/file: cannot open mesh file \"huge.obj\": it is 3.22 GB, more "
                          "than the 2.15 GB relrad reads for a mesh file"),
            std::string::npos)
      << r.output;
  const CliRun j = run_relrad("check " + (dir / "huge.json").string());
  EXPECT_EQ(j.exit_code, 1) << j.output;
  EXPECT_NE(j.output.find("huge.json: cannot open scene file: it is 105 MB, more than the 67.1 MB"),
            std::string::npos)
      << j.output;
}

// What a SIGKILL leaves (a temporary of a dead process) is removed by the next solve, view or
// fly writing into that folder; another live process's temporary is not touched.
TEST(StaleTemporaries, TheNextRunInTheFolderRemovesThem) {
  const TempFolder folder("stale-temporaries");
  solve_small(folder.path);
  write_bytes(folder.path / "p.json", R"({"format_version": 1, "worldline": {"type": "uniform",
      "start_m": [0, 0, 0.5], "beta": [0, 0, 0.1]}, "frames": {"count": 2, "duration_s": 1e-9}})");
  const std::string dir = folder.path.string(), host = temporary_host_name();
  const std::string runs[] = {
      "solve -q " + dir + "/scene.json -o " + dir + "/out.vtp",
      "view -q " + dir + "/solution.vtp --size 8x6 -o " + dir + "/a.png",
      "fly -q --size 8x6 " + dir + "/solution.vtp " + dir + "/p.json -o " + dir};
  for (const std::string& run : runs) {
    SCOPED_TRACE(run);
    const fs::path stale = folder.path / (".out.relrad-tmp-" + host + "-" + std::to_string(dead_pid()) + "-0.vtp");
    const fs::path live = folder.path / (".out.relrad-tmp-" + host + "-" + std::to_string(::getpid()) + "-0.vtp");
    write_bytes(stale, "partial");
    write_bytes(live, "in progress");
    const CliRun r = run_relrad(run);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(live));
    fs::remove(live);
  }
}

}  // namespace
}  // namespace relrad
