// RunFiles (issue 13, class 1): outputs compared with inputs and with each other by identity,
// outputs that are not regular files refused, inputs read by a scene registered as they are
// read; stale temporaries of dead processes removed (class 6); OutputBatch all or none (class 5).
#include <gtest/gtest.h>

#include <stdexcept>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/diagnostics.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/guards/atomic_file.hpp"
#include "io/guards/run_files.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

using namespace robust;

/// The message of the FileConflictError body throws (fails if it throws none).
template <class Body>
std::string conflict(Body body) {
  try {
    body();
  } catch (const FileConflictError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no FileConflictError";
  return "";
}

TEST(RunFiles, OutputMayNotBeAnInputByAnyName) {
  const TempFolder folder("run-files-inputs");
  const fs::path& dir = folder.path;
  fs::create_directory(dir / "sub");
  write_bytes(dir / "scene.json", "{}");
  fs::create_symlink(dir / "scene.json", dir / "link.json");
  fs::create_hard_link(dir / "scene.json", dir / "hard.json");
  for (const fs::path& same : {dir / "scene.json", dir / "sub" / ".." / "scene.json",
                               dir / "." / "scene.json", dir / "link.json", dir / "hard.json"}) {
    SCOPED_TRACE(same.string());
    RunFiles files;
    files.input(dir / "mesh.obj", "mesh file");  // missing: left to its reader
    files.input(dir / "scene.json", "scene file");
    EXPECT_NE(conflict([&] { files.output(same, "-o"); }).find("is the scene file"), std::string::npos);
  }
  // Inputs added after the outputs are checked too (a scene's meshes, as they are read).
  RunFiles files;
  files.output(dir / "link.json", "-o");
  EXPECT_NE(conflict([&] { files.input(dir / "scene.json", "scene file"); }).find("'" + (dir / "link.json").string() + "' (-o)"),
            std::string::npos);
  RunFiles other;
  other.input(dir / "scene.json", "scene file");
  EXPECT_NO_THROW(other.output(dir / "solution.vtp", "-o"));
  EXPECT_NO_THROW(other.output(dir / "sub" / "scene.json", "--fields"));
}

TEST(RunFiles, OutputsThatAreNotRegularFilesAreRefused) {
  const TempFolder folder("run-files-kinds");
  const fs::path& dir = folder.path;
  ASSERT_EQ(::mkfifo((dir / "pipe.vtp").c_str(), 0644), 0);
  fs::create_directory(dir / "folder.vtp");
  fs::create_symlink("loop.vtp", dir / "loop.vtp");
  fs::create_symlink("pipe.vtp", dir / "to_pipe.vtp");
  const std::pair<fs::path, const char*> cases[] = {
      {dir / "pipe.vtp", "is a FIFO"},          {dir / "to_pipe.vtp", "is a FIFO"},
      {dir / "folder.vtp", "is a folder"},      {dir / "loop.vtp", "symlink loop"},
      {"/dev/null", "is a character device"}};
  for (const auto& entry : cases) {
    const fs::path& file = entry.first;  // not a structured binding: clang 14 cannot capture one
    SCOPED_TRACE(file.string());
    RunFiles files;
    EXPECT_NE(conflict([&] { files.output(file, "-o"); }).find(entry.second), std::string::npos);
  }
  EXPECT_TRUE(fs::is_fifo(dir / "pipe.vtp"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST(RunFiles, AFileWrittenTwiceInOneRunIsRefused) {
  const TempFolder folder("run-files-twice");
  const fs::path& dir = folder.path;
  fs::create_directory(dir / "sub");
  write_bytes(dir / "old.png", "x");
  const std::pair<fs::path, fs::path> pairs[] = {
      {dir / "new.png", dir / "." / "new.png"},           // not there yet: folder and name
      {dir / "new.png", dir / "sub" / ".." / "new.png"},
      {dir / "old.png", dir / "sub" / ".." / "old.png"},  // there: device and inode
      {dir / "none" / "a.png", dir / "none" / "a.png"}};  // folder missing: the path itself
  for (const auto& pair : pairs) {
    const fs::path &first = pair.first, &second = pair.second;  // capturable by clang 14
    SCOPED_TRACE(second.string());
    RunFiles files;
    files.output(first, "-o");
    EXPECT_NE(conflict([&] { files.output(second, "--fields"); }).find("write it twice"),
              std::string::npos);
  }
  RunFiles files;
  files.output(dir / "new.png", "-o");
  EXPECT_NO_THROW(files.output(dir / "sub" / "new.png", "-o"));
}

// The active run sees every file a scene reads: a CSV spectrum and a mesh named by the scene
// are refused as outputs before meshing; without a run, the scene loads as usual.
TEST(RunFiles, FilesAScenesReadsJoinTheActiveRun) {
  const TempFolder folder("run-files-scene");
  const fs::path& dir = folder.path;
  write_bytes(dir / "grey.csv", "nm,v\n300,0.5\n900,0.5\n");
  write_bytes(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write_bytes(dir / "scene.json", R"({"format_version": 1, "meshing": {"patch_count": 50},
      "spectra": {"grey": {"type": "tabulated", "file": "grey.csv", "column": "v", "extend": "clamp"}},
      "materials": {"m": {"reflectance": "grey", "emission": 1}},
      "shapes": [{"type": "mesh", "file": "tri.obj", "material": "m"}]})");
  for (const char* read : {"grey.csv", "tri.obj"}) {
    SCOPED_TRACE(read);
    RunFiles files;
    files.output(dir / read, "-o");
    Diagnostics d;
    EXPECT_THROW(load_scene(dir / "scene.json", d), FileConflictError);
    EXPECT_EQ(read_bytes(dir / "grey.csv"), "nm,v\n300,0.5\n900,0.5\n");
  }
  Diagnostics d;
  EXPECT_GT(load_scene(dir / "scene.json", d).mesh.face_count(), 0);
}

TEST(RunFiles, StaleTemporariesOfDeadProcessesOfThisHostAreRemoved) {
  const TempFolder folder("run-files-stale");
  const fs::path& dir = folder.path;
  const std::string host = temporary_host_name();
  const std::string dead = std::to_string(dead_pid()), alive = std::to_string(::getppid());
  const std::string stale[] = {".out.relrad-tmp-" + host + "-" + dead + "-0.vtp",
                               ".frame_000003.relrad-tmp-" + host + "-" + dead + "-12.png",
                               ".out.relrad-tmp-" + dead + "-1.vtp"};  // before hosts were named
  const std::string kept[] = {".out.relrad-tmp-" + host + "-" + alive + "-0.vtp",
                              ".out.relrad-tmp-" + host + "-" + std::to_string(::getpid()) + "-0.vtp",
                              ".out.relrad-tmp-other-node-" + dead + "-0.vtp",  // a cluster shard
                              ".notes.txt", "out.relrad-tmp-" + dead + "-0.vtp"};
  for (const auto& name : stale) write_bytes(dir / name, "partial");
  for (const auto& name : kept) write_bytes(dir / name, "keep");
  EXPECT_EQ(remove_stale_temporaries(dir), 3);
  for (const auto& name : stale) EXPECT_FALSE(fs::exists(dir / name)) << name;
  for (const auto& name : kept) EXPECT_TRUE(fs::exists(dir / name)) << name;
  // The name temporary_path_for makes is one remove_stale_temporaries recognises as its own.
  const std::string mine = temporary_path_for(dir / "x.vtp").filename().string();
  EXPECT_NE(mine.find(".relrad-tmp-" + host + "-" + std::to_string(::getpid()) + "-"), std::string::npos);
}

TEST(OutputBatch, FilesAppearTogetherAtCommitOrNotAtAll) {
  const TempFolder folder("output-batch");
  const fs::path& dir = folder.path;
  const auto write = [](const fs::path& file, const std::string& text) {
    write_file_atomically(file, [&](const fs::path& temporary) { write_bytes(temporary, text); });
  };
  write_bytes(dir / "b.txt", "old b");
  {
    OutputBatch batch;
    write(dir / "a.txt", "new a");
    write(dir / "b.txt", "new b");
    EXPECT_FALSE(fs::exists(dir / "a.txt"));  // nothing before the commit
    EXPECT_EQ(read_bytes(dir / "b.txt"), "old b");
    batch.commit();
  }
  EXPECT_EQ(read_bytes(dir / "a.txt"), "new a");
  EXPECT_EQ(read_bytes(dir / "b.txt"), "new b");
  // A writer failing after others have finished: none of the batch's files appears.
  try {
    OutputBatch batch;
    write(dir / "c.txt", "new c");
    write(dir / "b.txt", "newer b");
    write_file_atomically(dir / "d.txt", [](const fs::path& temporary) {
      write_bytes(temporary, "partial");
      throw std::runtime_error("writer failed");
    });
    batch.commit();
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(snapshot(dir), (std::map<std::string, std::string>{{"a.txt", "new a"}, {"b.txt", "new b"}}));
  // Nested batches: the inner one takes the writes and commits them on its own.
  {
    OutputBatch outer;
    write(dir / "outer.txt", "o");
    {
      OutputBatch inner;
      write(dir / "inner.txt", "i");
      inner.commit();
    }
    EXPECT_TRUE(fs::exists(dir / "inner.txt"));
    EXPECT_FALSE(fs::exists(dir / "outer.txt"));
  }
  EXPECT_FALSE(fs::exists(dir / "outer.txt"));  // outer not committed
  EXPECT_EQ(snapshot(dir).size(), 3u) << names(snapshot(dir));
}

}  // namespace
}  // namespace relrad
