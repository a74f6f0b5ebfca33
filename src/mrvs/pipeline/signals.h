#pragma once
// SIGINT / SIGTERM set a flag that the run loops poll, so that a stopped run still finalises its files.
#include <atomic>

namespace mrvs::pipeline {

/// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>& InstallStopSignals();
/// The signal that set the flag (0 if none).
int StopSignal();
/// "interrupted (SIGINT)" / "interrupted (SIGTERM)".
const char* StopReason();

}  // namespace mrvs::pipeline
