// SIGINT, SIGTERM and SIGHUP: a long run stops without leaving a corrupt or temporary file behind.
#pragma once

#include <filesystem>

namespace relrad {

/// Install the SIGINT/SIGTERM/SIGHUP handlers (idempotent; run_cli calls it). On a signal,
/// unless a StopPolling is alive, the handler removes every registered temporary file and ends
/// the process at once with exit code 128 + signal (130 for SIGINT, 143 for SIGTERM, 129 for
/// SIGHUP: a closed terminal or ssh session is treated as SIGTERM). Outputs are
/// written through temporaries renamed into place (io/guards/atomic_file.hpp), so a final output is
/// either the previous complete file or absent.
void install_signal_handlers();

/// True once SIGINT, SIGTERM or SIGHUP has arrived; for loops that poll (see StopPolling).
bool stop_requested();

/// The signal that arrived (SIGINT, SIGTERM, SIGHUP), 0 if none.
int stop_signal();

/// While one of these lives, a long loop promises to poll stop_requested() between units of
/// work (frames, iterations) and to stop cleanly itself, e.g. so that a fly-through can resume:
/// the first signal then only sets the flag; a second one still removes the temporaries and
/// exits at once.
class StopPolling {
 public:
  StopPolling();
  ~StopPolling();
  StopPolling(const StopPolling&) = delete;
  StopPolling& operator=(const StopPolling&) = delete;
};

/// Registers a temporary file for removal by the signal handler while this object lives. At
/// most 256 at a time (the handler cannot allocate); further ones are not registered.
class TemporaryFileGuard {
 public:
  explicit TemporaryFileGuard(const std::filesystem::path& temporary);
  ~TemporaryFileGuard();
  TemporaryFileGuard(const TemporaryFileGuard&) = delete;
  TemporaryFileGuard& operator=(const TemporaryFileGuard&) = delete;

 private:
  int m_slot = -1;
};

}  // namespace relrad
