// mrvs_sweep run-point DIR INDEX: one point of a planned sweep, as a full mrvs_run into its folder (what
// each slot of the local pool and each Slurm array task runs); its point.json says how it ended.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/launcher.h"
#include "mrvs/common/process.h"
#include "mrvs/summary/sweep_folder.h"
#include "sweep_common.h"

namespace mrvs::apps::sweep {
namespace {

using Clock = std::chrono::steady_clock;
using experiment::PointState;
using summary::PointFile;

cli::CommandSpec RunPointCommand() {
  cli::CommandSpec c = SweepCommandSpec("run-point");
  c.summary = "Runs point INDEX of a planned sweep DIR (each Slurm array task runs this).";
  c.positionals = {{"DIR", "the sweep's folder (planned by run)"}, {"INDEX", "the point, from 0"}};
  c.flags = {{"force", "", "run it even if it is done"},
             {"camera-run-id", "ID", "the run id that the slot's camera worker serves (the local pool)", false, true}};
  return c;
}

// Everything this process and the run print goes to the point's run.log from here on.
void PrintToLog(const std::string& log) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError("cannot create " + log + ": " + std::strerror(errno));
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(fd, STDOUT_FILENO);
  ::dup2(fd, STDERR_FILENO);
  ::close(fd);
}

int RunPoint(const std::vector<std::string>& argv) {
  const cli::CommandArgs a = cli::ParseCommand(RunPointCommand(), argv);
  const Plan plan = ReadPlan(a.positional[0]);
  size_t pos = 0;
  long index = -1;
  try {
    index = std::stol(a.positional[1], &pos);
  } catch (const std::exception&) {
  }
  if (pos != a.positional[1].size() || index < 0 || static_cast<size_t>(index) >= plan.size())
    throw UserError(
        fmt::format("run-point: INDEX {} is not a point of {} (0 to {})", a.positional[1], plan.dir, plan.size() - 1));
  const size_t i = static_cast<size_t>(index);
  const std::string name = plan.Name(i);
  const std::string dir = plan.PointDir(i);
  if (!a.switches.count("force") && plan.Done(i)) {
    fmt::print("mrvs_sweep: {} already done\n", name);
    return 0;
  }
  InstallSignals();
  PrintToLog(summary::InPoint(dir, PointFile::kLog));
  std::vector<std::string> run = {SelfDir() + "/mrvs_run", "--config", summary::InPoint(dir, PointFile::kScenario),
                                  "--out", dir};
  if (a.values.count("camera-run-id")) {  // the pool's camera worker of this slot serves it
    run.insert(run.end(), {"--camera", "attached", "--run-id", a.Value("camera-run-id")});
  }
  if (!plan.doc.lcm_url.empty()) {
    run.push_back("--lcm-url");
    run.push_back(plan.doc.lcm_url);
  }
  char host[256] = "";
  ::gethostname(host, sizeof(host) - 1);
  const auto t0 = Clock::now();
  RunLauncher launcher(/*with_loop_socket=*/false);
  ChildProcess& c = launcher.Start("mrvs_run", run);
  launcher.Wait(grace::kRunCommandSec, StopFlag(), &StopSignal);
  experiment::PointStatus status;
  status.name = name;
  status.index = static_cast<int>(i);
  status.wall_sec = std::chrono::duration<double>(Clock::now() - t0).count();
  const bool ok = c.ok() && plan.Done(i);
  status.status = ok ? PointState::kDone : Stopped() ? PointState::kInterrupted : PointState::kFailed;
  status.exit_status = c.status();
  if (!ok) status.error = Stopped() ? "interrupted" : c.last_line.empty() ? "mrvs_run " + c.HowEnded() : c.last_line;
  status.host = host;
  status.Write(summary::InPoint(dir, PointFile::kStatus));
  return ok ? 0 : 1;
}

MRVS_SWEEP_COMMAND({/*rank=*/1, RunPointCommand, RunPoint});

}  // namespace
}  // namespace mrvs::apps::sweep
