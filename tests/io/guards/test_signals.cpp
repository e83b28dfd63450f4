// SIGINT, SIGTERM and SIGHUP: the handler removes registered temporaries and exits 128 + signal, unless
// a loop polls (StopPolling); `relrad solve` killed mid-run leaves no output and no temporary.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <thread>

#include <spawn.h>

#include "io/guards/signals.hpp"
#include "test_robust_support.hpp"

extern char** environ;

namespace relrad {
namespace {

using namespace robust;

/// Run body in a forked child and return its wait status.
template <class Body>
int in_child(Body body) {
  const pid_t pid = fork();
  if (pid == 0) {
    body();
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

TEST(Signals, HandlerRemovesRegisteredTemporariesAndExitsWith128PlusSignal) {
  const TempFolder folder("signal-handler");
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {  // SIGHUP: a closed terminal or ssh
    const fs::path temporary = folder.path / ".out.relrad-tmp-1.vtp";
    const fs::path unrelated = folder.path / "keep.txt";
    write_bytes(temporary, "partial");
    write_bytes(unrelated, "input");
    const int status = in_child([&] {
      install_signal_handlers();
      const TemporaryFileGuard guard(temporary);
      std::raise(signal);
    });
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + signal);
    EXPECT_FALSE(fs::exists(temporary));
    EXPECT_EQ(read_bytes(unrelated), "input");
  }
}

TEST(Signals, FinishedGuardsAreNotRemoved) {
  const TempFolder folder("signal-released");
  const fs::path done = folder.path / "renamed.vtp";
  write_bytes(done, "complete");
  const int status = in_child([&] {
    install_signal_handlers();
    { const TemporaryFileGuard guard(done); }
    std::raise(SIGTERM);
  });
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_EQ(read_bytes(done), "complete");
}

TEST(Signals, PollingLoopGetsTheFlagAndStopsItself) {
  const int status = in_child([] {
    install_signal_handlers();
    const StopPolling polling;
    if (stop_requested()) _exit(10);
    std::raise(SIGINT);
    _exit(stop_requested() && stop_signal() == SIGINT ? 0 : 11);
  });
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // A second signal ends the process even while polling.
  const int twice = in_child([] {
    install_signal_handlers();
    const StopPolling polling;
    std::raise(SIGTERM);
    std::raise(SIGTERM);
    _exit(0);
  });
  ASSERT_TRUE(WIFEXITED(twice));
  EXPECT_EQ(WEXITSTATUS(twice), 128 + SIGTERM);
}

/// Start `relrad solve` on a scene that runs for many seconds, signal it after delay, and check
/// that it stopped with 128 + signal and left only the scene in its folder.
void interrupt_solve(int signal, std::chrono::milliseconds delay) {
  const TempFolder folder("signal-solve-" + std::to_string(signal) + "-" +
                          std::to_string(delay.count()));
  write_bytes(folder.path / "scene.json", sphere_scene(60000, 64));
  const std::string scene = (folder.path / "scene.json").string();
  const std::string out = (folder.path / "out.vtp").string();
  const char* argv[] = {RELRAD_BINARY, "solve", "-q", scene.c_str(), "-o", out.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, RELRAD_BINARY, nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  std::this_thread::sleep_for(delay);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, WNOHANG), 0) << "the solve ended before the signal: use a bigger scene";
  kill(pid, signal);
  waitpid(pid, &status, 0);
  // The handler exits with 128 + signal; a signal that arrives while the process is still
  // loading its libraries, before run_cli installed the handler, ends it by the default action
  // (no file can exist yet). Either way the shell sees 128 + signal; anything else is a bug.
  if (WIFSIGNALED(status)) EXPECT_EQ(WTERMSIG(status), signal);
  else EXPECT_EQ(WEXITSTATUS(status), 128 + signal);
  const auto files = snapshot(folder.path);
  EXPECT_EQ(files.size(), 1u) << names(files);
  EXPECT_EQ(files.count("scene.json"), 1u);
}

TEST(Signals, TerminatedSolveLeavesNoOutputAndNoTemporary) {
  interrupt_solve(SIGTERM, std::chrono::milliseconds(1500));
  interrupt_solve(SIGTERM, std::chrono::milliseconds(4000));
}

TEST(Signals, InterruptedSolveLeavesNoOutputAndNoTemporary) {
  interrupt_solve(SIGINT, std::chrono::milliseconds(1500));
}

// A closed terminal or ssh session (SIGHUP) is handled like SIGTERM: exit 129, nothing left.
TEST(Signals, HungUpSolveLeavesNoOutputAndNoTemporary) {
  interrupt_solve(SIGHUP, std::chrono::milliseconds(1500));
}

}  // namespace
}  // namespace relrad
