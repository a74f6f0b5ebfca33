#pragma once
// mrvs_sweep run's local backend: the planned points run on this machine, `jobs` at once, each a
// run-point child; the pool's camera workers keep a camera process up per slot (docs/SWEEP.md).
#include <string>

#include "sweep_common.h"

namespace mrvs::apps::sweep {

/// Runs every point of `plan` that is not done (every one with `force`), then collect; with `warm`, each
/// slot's points are served by its camera worker (else each point starts its own camera). Returns the
/// exit code: 0, 1 when a point failed, 130 when stopped by SIGINT or SIGTERM (InstallSignals).
int RunLocalPool(const Plan& plan, int jobs, bool force, bool warm, const std::string& url);

}  // namespace mrvs::apps::sweep
