#include "io/cli/progress.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <unistd.h>

namespace relrad {

ProgressBar::ProgressBar(bool quiet, std::vector<ProgressStep> plan)
    : m_active(!quiet && isatty(STDERR_FILENO)), m_plan(std::move(plan)),
      m_start(std::chrono::steady_clock::now()) {
  double total = 0.0;
  for (const ProgressStep& s : m_plan) total += std::max(s.weight, 0.0);
  double sum = 0.0;
  for (const ProgressStep& s : m_plan) {
    m_before.push_back(total > 0 ? sum / total : 0.0);
    sum += std::max(s.weight, 0.0);
  }
  m_before.push_back(1.0);
}

ProgressBar::~ProgressBar() {
  // Left by an error: end the line as it is, so the error reads below the bar.
  if (std::uncaught_exceptions() > 0)
    pause();
  else
    done();
}

static std::string format_seconds(double s) {
  char text[32];
  if (s < 60)
    std::snprintf(text, sizeof text, "%.0fs", s);
  else
    std::snprintf(text, sizeof text, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return text;
}

void ProgressBar::update(const std::string& phase, double fraction) {
  std::lock_guard lock(m_mutex);
  fraction = std::clamp(fraction, 0.0, 1.0);
  const bool new_phase = phase != m_phase;
  if (m_plan.empty()) {
    // No plan: each new phase is a new step of equal weight whose end is unknown; the bar
    // shows the phase's own fraction and restarts only with a new name.
    if (new_phase) m_overall = 0.0;
    m_overall = std::max(m_overall, fraction);
  } else {
    for (std::size_t s = m_step + 1; m_plan[m_step].phase != phase && s < m_plan.size(); ++s)
      if (m_plan[s].phase == phase) m_step = s;
    if (m_plan[m_step].phase == phase) {
      const double at = m_before[m_step] + (m_before[m_step + 1] - m_before[m_step]) * fraction;
      m_overall = std::max(m_overall, at);
    }
  }
  m_phase = phase;
  const auto now = std::chrono::steady_clock::now();
  if (!m_active) return;
  if (!new_phase && now - m_last_draw < std::chrono::milliseconds(100) && fraction < 1.0) return;
  draw(now);
}

void ProgressBar::replan(std::vector<ProgressStep> steps) {
  std::lock_guard lock(m_mutex);
  if (m_plan.empty()) return;
  const double start = m_before[m_step + 1];
  m_plan.resize(m_step + 1);
  m_before.resize(m_step + 2);
  double total = 0.0, sum = 0.0;
  for (const ProgressStep& s : steps) total += std::max(s.weight, 0.0);
  for (ProgressStep& s : steps) {
    sum += std::max(s.weight, 0.0);
    m_before.push_back(total > 0 ? start + (1.0 - start) * sum / total : start);
    m_plan.push_back(std::move(s));
  }
  m_before.back() = 1.0;
}

void ProgressBar::draw(std::chrono::steady_clock::time_point now) {
  m_last_draw = now;
  const double elapsed = std::chrono::duration<double>(now - m_start).count();
  const std::string eta =
      m_overall > 0.01 && m_overall < 1.0
          ? " ETA " + format_seconds(elapsed * (1 - m_overall) / m_overall)
          : "";
  constexpr int width = 30;
  std::string bar(static_cast<int>(m_overall * width + 0.5), '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r\033[K%-16s [%s] %5.1f%% %s%s", m_phase.c_str(), bar.c_str(),
               100 * m_overall, format_seconds(elapsed).c_str(), eta.c_str());
  std::fflush(stderr);
  m_drawn = true;
}

double ProgressBar::overall() const {
  std::lock_guard lock(m_mutex);
  return m_overall;
}

void ProgressBar::pause() {
  std::lock_guard lock(m_mutex);
  if (!m_active || !m_drawn) return;
  std::fputc('\n', stderr);
  m_drawn = false;
}

void ProgressBar::done() {
  std::lock_guard lock(m_mutex);
  if (!m_active || !m_drawn) return;
  m_overall = 1.0;
  draw(std::chrono::steady_clock::now());
  std::fputc('\n', stderr);
  m_drawn = false;
}

}  // namespace relrad
