#pragma once
// What every app does first: load the scenario named by --config with the --set overrides, answer
// --check and --print-scenario; and what every app that makes a run folder records in it.
#include <string>

#include "mrvs/common/cli.h"
#include "mrvs/io/json.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::apps {

/// Loads and validates the scenario of the command line, and --out by the rule of output.dir (UserError
/// on any problem).
scenario::Scenario LoadScenario(const cli::Args& args);

/// The output folder: --out, else the scenario's output.dir. Created (with parents); RunError if it cannot be.
std::string OutputDir(const cli::Args& args, const scenario::Scenario& s);

/// --check prints "<file>: ok (<name>, hash <hash>)"; --print-scenario prints the resolved scenario (as
/// scenario.yaml would hold it). Returns true when either was given: the app then exits 0.
bool ReportCheck(const cli::Args& args, const scenario::Scenario& s);

/// Writes DIR/scenario.yaml (atomically): the resolved scenario with output.dir = DIR, after comment
/// lines that record the version, the command line, the scenario file and its overrides, and the hash.
/// `--config DIR/scenario.yaml` repeats the run.
void WriteScenarioFile(const std::string& dir, const cli::Args& args, const scenario::Scenario& s);

/// How a run was made, for summary.json: mrvs version, git describe (when built from a checkout), the
/// command line, the scenario file, the overrides, the resolved scenario's hash and RunEnvironment().
io::Json Provenance(const cli::Args& args, const scenario::Scenario& s);
/// The environment variables that change how a run goes (MRVS_*, LCM_DEFAULT_URL, LP_NUM_THREADS,
/// GALLIUM_DRIVER) that are set, by name: provenance's "environment".
io::Json RunEnvironment();

}  // namespace mrvs::apps
