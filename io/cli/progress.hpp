// Progress on a terminal for long work (solve, fly-through); silent when quiet or not a terminal.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace relrad {

/// A one-line progress bar on stderr: phase, percentage, elapsed and estimated remaining time.
/// Draws only when stderr is a terminal and quiet is false; at most ten redraws a second.
/// Thread-safe: update may be called from worker threads.
class ProgressBar {
 public:
  explicit ProgressBar(bool quiet);
  ~ProgressBar();
  /// fraction in [0, 1] of the named phase.
  void update(const std::string& phase, double fraction);
  /// Finish the current line.
  void done();
  bool active() const { return m_active; }

 private:
  bool m_active;
  bool m_drawn = false;
  std::mutex m_mutex;
  std::string m_phase;
  std::chrono::steady_clock::time_point m_phase_start, m_last_draw;
};

}  // namespace relrad
