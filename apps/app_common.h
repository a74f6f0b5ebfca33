#pragma once
// What every app does first: load the scenario named by --config with the --set overrides, and
// answer --check.
#include <string>

#include "mrvs/common/cli.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::apps {

/// Loads and validates the scenario of the command line, and --out by the rule of output.dir (UserError
/// on any problem).
scenario::Scenario LoadScenario(const cli::Args& args);

/// The output folder: --out, else the scenario's output.dir. Created (with parents); RunError if it cannot be.
std::string OutputDir(const cli::Args& args, const scenario::Scenario& s);

/// For --check: prints "<file>: ok (<name>, hash <hash>)" and returns true when --check was given.
bool ReportCheck(const cli::Args& args, const scenario::Scenario& s);

}  // namespace mrvs::apps
