#include "io/guards/signals.hpp"

#include <atomic>
#include <csignal>
#include <cstring>

#include <unistd.h>

namespace relrad {

namespace {

// Everything the handler touches is static and lock-free: a signal handler may only use
// async-signal-safe calls (unlink, write, _exit) and lock-free atomics.
// A frame of `fly` holds up to five temporaries until its batch commits, and frames run side by
// side on every core.
constexpr int slot_count = 256;
constexpr std::size_t path_capacity = 4096;  // PATH_MAX on Linux

enum SlotState : int { free_slot = 0, filling = 1, ready = 2 };

char g_paths[slot_count][path_capacity];
std::atomic<int> g_state[slot_count];
std::atomic<int> g_signal{0};
std::atomic<int> g_signal_count{0};
std::atomic<int> g_pollers{0};
std::atomic<bool> g_installed{false};

void remove_temporaries() {
  for (int i = 0; i < slot_count; ++i)
    if (g_state[i].load() == ready) ::unlink(g_paths[i]);
}

void say(const char* text) {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

extern "C" void handle_stop_signal(int signal) {
  g_signal.store(signal);
  const int count = g_signal_count.fetch_add(1);
  if (g_pollers.load() > 0 && count == 0) {
    say(signal == SIGINT ? "\nrelrad: interrupted; stopping after the current step\n"
        : signal == SIGHUP ? "\nrelrad: hangup; stopping after the current step\n"
                           : "\nrelrad: terminated; stopping after the current step\n");
    return;
  }
  remove_temporaries();
  say(signal == SIGINT ? "\nrelrad: interrupted; no output written\n"
      : signal == SIGHUP ? "\nrelrad: hangup; no output written\n"
                         : "\nrelrad: terminated; no output written\n");
  ::_exit(128 + signal);
}

}  // namespace

void install_signal_handlers() {
  static_assert(std::atomic<int>::is_always_lock_free);
  if (g_installed.exchange(true)) return;
  struct sigaction action {};
  action.sa_handler = handle_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);  // the terminal or ssh session closed: same as SIGTERM
}

bool stop_requested() { return g_signal.load() != 0; }

int stop_signal() { return g_signal.load(); }

StopPolling::StopPolling() { g_pollers.fetch_add(1); }

StopPolling::~StopPolling() { g_pollers.fetch_sub(1); }

TemporaryFileGuard::TemporaryFileGuard(const std::filesystem::path& temporary) {
  const std::string& text = temporary.native();
  if (text.size() >= path_capacity) return;
  for (int i = 0; i < slot_count; ++i) {
    int expected = free_slot;
    if (!g_state[i].compare_exchange_strong(expected, filling)) continue;
    std::memcpy(g_paths[i], text.c_str(), text.size() + 1);
    g_state[i].store(ready);
    m_slot = i;
    return;
  }
}

TemporaryFileGuard::~TemporaryFileGuard() {
  if (m_slot >= 0) g_state[m_slot].store(free_slot);
}

}  // namespace relrad
