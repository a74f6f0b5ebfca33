#pragma once
// What mrvs_sweep's subcommands share: their registry (each subcommand's .cc registers itself with
// MRVS_SWEEP_COMMAND, as apps/subcommand.h does for the scenario apps; main.cc dispatches), the planned
// sweep that run-point, collect and status read, the stop flag of SIGINT / SIGTERM, and small helpers.
#include <atomic>
#include <string>
#include <vector>

#include "mrvs/common/cli.h"
#include "mrvs/experiment/sweep_plan.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::apps::sweep {

/// A subcommand: its arguments, options and help (cli::CommandSpec), and what runs it on the arguments
/// after its name; `rank` orders the subcommands in --help.
struct SweepCommand {
  int rank;
  cli::CommandSpec (*spec)();
  int (*run)(const std::vector<std::string>& args);
};

/// Every registered subcommand, in the order of their ranks.
std::vector<SweepCommand> SweepCommands();

struct SweepCommandRegistrar {
  explicit SweepCommandRegistrar(SweepCommand c);
};

/// A CommandSpec of mrvs_sweep's: its app and name set.
cli::CommandSpec SweepCommandSpec(const std::string& name);

/// A planned sweep: its folder and its sweep.json.
struct Plan {
  std::string dir;
  experiment::SweepPlan doc;
  size_t size() const { return doc.points.size(); }
  const std::string& Name(size_t i) const { return doc.points[i].name; }
  std::string PointDir(size_t i) const { return summary::PointDir(dir, Name(i)); }
  bool Done(size_t i) const { return experiment::PointIsDone(doc, dir, i); }
};

/// The plan of the sweep folder `dir`; UserError (exit 2) for a folder that holds none, or a sweep.json
/// that is not one (naming the file and the key).
Plan ReadPlan(const std::string& dir);

/// Collect: sweep.csv, sweep.json, the figures and the pages; prints the counts (unless `quiet`) and the
/// failed points. 1 when a point failed.
int Collect(const std::string& dir, bool quiet);

/// SIGINT and SIGTERM set the stop flag (the pool and run-point forward them and end).
void InstallSignals();
const std::atomic<bool>& StopFlag();
bool Stopped();
/// The signal that set the flag (0: none).
int StopSignal();

/// The folder of this binary, where the other mrvs binaries are.
std::string SelfDir();
/// The value of --FLAG as an integer in [1, max]; UserError otherwise.
int PositiveInt(const std::string& flag, const std::string& text, int max);
/// The path of `program` on the PATH, "" when it is not there.
std::string FindOnPath(const std::string& program);

}  // namespace mrvs::apps::sweep

#define MRVS_SWEEP_COMMAND_CAT2(a, b) a##b
#define MRVS_SWEEP_COMMAND_CAT(a, b) MRVS_SWEEP_COMMAND_CAT2(a, b)
/// MRVS_SWEEP_COMMAND({rank, SpecFunction, RunFunction});
#define MRVS_SWEEP_COMMAND(...)                                             \
  static ::mrvs::apps::sweep::SweepCommandRegistrar MRVS_SWEEP_COMMAND_CAT( \
      mrvs_sweep_command_, __LINE__)(::mrvs::apps::sweep::SweepCommand __VA_ARGS__)
