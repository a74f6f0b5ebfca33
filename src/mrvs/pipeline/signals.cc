#include "mrvs/pipeline/signals.h"

#include <csignal>

namespace mrvs::pipeline {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
extern "C" void OnStopSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}
}  // namespace

const std::atomic<bool>& InstallStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

int StopSignal() { return g_signal.load(); }

const char* StopReason() { return g_signal.load() == SIGTERM ? "interrupted (SIGTERM)" : "interrupted (SIGINT)"; }

}  // namespace mrvs::pipeline
