// Progress on a terminal for long work (check, solve, view, fly); silent when quiet or not a
// terminal.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

namespace relrad {

/// One step of a command's work: the phase name its code reports (e.g. "meshing", "form
/// factors") and the step's share of the command's time (any positive unit; shares are
/// normalised over the plan). A phase may appear in several steps (each solve pass builds
/// links again): a report of it moves the bar to its next step.
struct ProgressStep {
  std::string phase;
  double weight = 1.0;
};

/// A one-line progress bar on stderr over all the phases of one command: the current phase's
/// name, one overall percentage that never goes back, the elapsed time and an ETA from the
/// overall rate. Draws only when stderr is a terminal and quiet is false, at most ten times a
/// second. Thread-safe: update may be called from worker threads.
class ProgressBar {
 public:
  /// plan: the command's steps in order; empty: one step per phase as it is reported.
  explicit ProgressBar(bool quiet, std::vector<ProgressStep> plan = {});
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// fraction in [0, 1] of the named phase. A phase that is not the current step's moves to
  /// the next step of that name (steps skipped count as done); a phase the plan lacks keeps the
  /// bar where it is, under the new name.
  void update(const std::string& phase, double fraction);
  /// Replace the steps after the current one with steps (their shares spread over what is
  /// left of the bar): for a plan that becomes known only once the work has started (a scene
  /// file's own solver settings, read after the bar began with "meshing").
  void replan(std::vector<ProgressStep> steps);
  /// End the line drawn so far, so that other text can follow on stderr; the next update
  /// draws the bar again below it.
  void pause();
  /// Finish the line (the bar shows 100%).
  void done();
  bool active() const { return m_active; }
  /// The overall fraction shown, in [0, 1]; non-decreasing (computed also when not drawn).
  double overall() const;

 private:
  void draw(std::chrono::steady_clock::time_point now);

  bool m_active;
  bool m_drawn = false;
  mutable std::mutex m_mutex;
  std::vector<ProgressStep> m_plan;
  std::vector<double> m_before;  // the plan's weight before each step, normalised
  std::size_t m_step = 0;
  double m_overall = 0.0;
  std::string m_phase;
  std::chrono::steady_clock::time_point m_start, m_last_draw;
};

}  // namespace relrad
