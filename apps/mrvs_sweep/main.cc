// mrvs_sweep: parameter sweeps (docs/SWEEP.md).
//   mrvs_sweep run FILE --out DIR [--jobs N] [--force] [--lcm-url URL]
//              [--backend local|slurm] [--partition P] [--max-parallel K] [--time MIN]
//   mrvs_sweep run-point DIR INDEX [--force]   one point (what each Slurm array task runs)
//              [--camera-run-id ID]           ... with the camera worker told to serve run ID
//   mrvs_sweep collect DIR                      sweep.csv, sweep.json, plots, sweep.html
//   mrvs_sweep status DIR                       done / running / failed, with squeue for a Slurm sweep
// Every point is resolved and validated before anything runs (a bad point: exit 2, naming it). Points run
// as full mrvs_run commands, each with its own run id, so that any number share one LCM URL. Locally, each
// slot of the pool keeps one camera process up for all its points (mrvs_camera worker; --camera-per-point:
// a camera process per point, as each Slurm task has).
//
// Each subcommand lives in its own file in this folder (run.cc with the local pool in local_pool.cc,
// run_point.cc, collect.cc, status.cc) and registers itself (sweep_common.h); this file dispatches.
#include <string>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"
#include "mrvs/common/process.h"
#include "sweep_common.h"

namespace {

using mrvs::UserError;
using mrvs::apps::sweep::SweepCommand;
using mrvs::cli::CommandSpec;

// mrvs_sweep --help: every subcommand's line and what it does; `mrvs_sweep SUBCOMMAND --help` has its options.
std::string Usage(const std::vector<CommandSpec>& commands) {
  std::string text;
  for (size_t i = 0; i < commands.size(); ++i)
    text += mrvs::cli::Wrapped(std::string(i == 0 ? "usage: " : "       ") + mrvs::cli::CommandLine(commands[i]),
                               7 + commands[i].app.size() + 1 + commands[i].name.size() + 1);
  for (const CommandSpec& c : commands) text += "\n" + c.name + ":\n" + c.summary + "\n";
  text += "\n'mrvs_sweep SUBCOMMAND --help' describes its arguments and options.\n";
  text += "\nexit codes: 0 success, 2 bad usage or a bad sweep file or point, 1 a point failed or a run error\n";
  return text;
}

int Main(int argc, char** argv) {
  mrvs::PreferHugePagesInChildren();  // for the camera workers and the runs (each run's mrvs_run too)
  mrvs::PrefaultLibrariesInChildren();
  const std::vector<SweepCommand> commands = mrvs::apps::sweep::SweepCommands();
  std::vector<CommandSpec> specs;
  for (const SweepCommand& c : commands) specs.push_back(c.spec());
  std::vector<std::string> args(argv + 1, argv + argc);
  const SweepCommand* command = nullptr;
  const CommandSpec* spec = nullptr;
  for (size_t i = 0; i < commands.size(); ++i)
    if (!args.empty() && args[0] == specs[i].name) command = &commands[i], spec = &specs[i];
  for (const auto& s : args) {
    if (s == "--") break;
    if (s == "--help" || s == "-h") {
      fmt::print("mrvs_sweep {} - parameter sweeps of mrvs runs\n\n{}", mrvs::cli::Version(),
                 spec ? mrvs::cli::CommandHelp(*spec) : Usage(specs));
      return 0;
    }
    if (s == "--version") {
      fmt::print("mrvs_sweep {}\n", mrvs::cli::Version());
      return 0;
    }
  }
  if (args.empty()) {
    std::string names;
    for (const CommandSpec& c : specs) names += (names.empty() ? "" : ", ") + c.name;
    throw UserError("a subcommand is required (one of: " + names + "); see --help");
  }
  if (!command) throw UserError("unknown subcommand '" + args[0] + "'; see --help");
  return command->run(std::vector<std::string>(args.begin() + 1, args.end()));
}

}  // namespace

int main(int argc, char** argv) {
  return mrvs::cli::RunGuarded("mrvs_sweep", [&] { return Main(argc, argv); });
}
