#include "io/cli/progress.hpp"

#include <cstdio>
#include <unistd.h>

namespace relrad {

ProgressBar::ProgressBar(bool quiet) : m_active(!quiet && isatty(STDERR_FILENO)) {}

ProgressBar::~ProgressBar() { done(); }

static std::string format_seconds(double s) {
  char text[32];
  if (s < 60)
    std::snprintf(text, sizeof text, "%.0fs", s);
  else
    std::snprintf(text, sizeof text, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return text;
}

void ProgressBar::update(const std::string& phase, double fraction) {
  if (!m_active) return;
  std::lock_guard lock(m_mutex);
  auto now = std::chrono::steady_clock::now();
  if (phase != m_phase) {
    m_phase = phase;
    m_phase_start = now;
  } else if (now - m_last_draw < std::chrono::milliseconds(100) && fraction < 1.0) {
    return;
  }
  m_last_draw = now;
  fraction = fraction < 0 ? 0 : (fraction > 1 ? 1 : fraction);
  double elapsed = std::chrono::duration<double>(now - m_phase_start).count();
  std::string eta = fraction > 0.01 ? " ETA " + format_seconds(elapsed * (1 - fraction) / fraction) : "";
  constexpr int width = 30;
  int filled = static_cast<int>(fraction * width + 0.5);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r\033[K%-14s [%s] %5.1f%% %s%s", phase.c_str(), bar.c_str(),
               100 * fraction, format_seconds(elapsed).c_str(), eta.c_str());
  std::fflush(stderr);
  m_drawn = true;
}

void ProgressBar::done() {
  if (!m_active) return;
  std::lock_guard lock(m_mutex);
  if (m_drawn) std::fputc('\n', stderr);
  m_drawn = false;
}

}  // namespace relrad
