#include "kdrrf/cli/stop_signals.h"

#include <csignal>

namespace kdrrf::cli {
namespace {

// Lock-free atomics are the state a signal handler may touch.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

void onStop(int signal) {
  g_signal.store(signal);
  g_stop.store(true);
  std::signal(signal, SIG_DFL);  // a second one ends the process at once
}

}  // namespace

StopSignals::StopSignals() {
  g_stop.store(false);
  g_signal.store(0);
  std::signal(SIGINT, onStop);
  std::signal(SIGTERM, onStop);
}

StopSignals::~StopSignals() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>& StopSignals::flag() const { return g_stop; }

int StopSignals::exitCode() const { return 128 + g_signal.load(); }

}  // namespace kdrrf::cli
