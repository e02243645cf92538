#include "stop_signal.h"

#include <csignal>

namespace lyapcert::cli {
namespace {

constexpr int kExitSignalBase = 128;
constexpr int kExitError = 2;

// Written only by the handler; lock-free atomics are async-signal-safe.
std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

extern "C" void StopHandler(int signal_number) {
  g_stop_signal.store(signal_number);
  g_stop_requested.store(true);
}

}  // namespace

const std::atomic<bool>* InstallStopSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = StopHandler;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking read returns at once
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  return &g_stop_requested;
}

int StopSignal() { return g_stop_signal.load(); }

int MonitorExitCode(const MonitorSummary& summary) {
  if (summary.end == MonitorEnd::kStopRequested) return kExitSignalBase + StopSignal();
  return summary.output_error.empty() ? 0 : kExitError;
}

}  // namespace lyapcert::cli
