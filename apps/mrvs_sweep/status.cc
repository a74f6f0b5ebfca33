// mrvs_sweep status DIR: the points done, failed, interrupted and not done, from their folders, and for a
// Slurm sweep what squeue says of its job's tasks.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/process.h"
#include "mrvs/experiment/sweep_plan.h"
#include "mrvs/summary/sweep_folder.h"
#include "sweep_common.h"

namespace mrvs::apps::sweep {
namespace {

namespace fs = std::filesystem;
using experiment::PointState;

cli::CommandSpec StatusCommand() {
  cli::CommandSpec c = SweepCommandSpec("status");
  c.summary = "Counts the points done, failed, running and pending (and asks squeue for a Slurm sweep).";
  c.positionals = {{"DIR", "the sweep's folder"}};
  return c;
}

// One line on the Slurm job of the sweep (DIR/slurm/job_id): its tasks' states, as squeue counts them.
void PrintSlurmJob(const std::string& job_file) {
  std::string job;
  if (std::FILE* f = std::fopen(job_file.c_str(), "r")) {
    char buf[64] = "";
    if (std::fgets(buf, sizeof(buf), f)) job = buf;
    std::fclose(f);
  }
  job = job.substr(0, job.find('\n'));
  const std::string squeue = FindOnPath("squeue");
  if (squeue.empty()) {
    fmt::print("  Slurm job {}: squeue is not on the PATH (Debian package slurm-client)\n", job);
    return;
  }
  std::string out;
  const ChildProcess r = RunCaptured("squeue", {squeue, "-h", "-r", "-j", job, "-o", "%T"}, &out);
  std::map<std::string, int> states;
  size_t begin = 0;
  while (begin < out.size()) {
    const size_t nl = std::min(out.find('\n', begin), out.size());
    const std::string line = out.substr(begin, nl - begin);
    if (!line.empty()) states[line] += 1;
    begin = nl + 1;
  }
  std::string text;
  for (const auto& [s, n] : states) text += fmt::format("{}{} {}", text.empty() ? "" : ", ", n, s);
  if (!r.ok() && out.empty()) text = "not in the queue (finished)";
  fmt::print("  Slurm job {}: {}\n", job, text.empty() ? "no task in the queue (finished)" : text);
}

int Status(const std::vector<std::string>& argv) {
  const std::string dir = cli::ParseCommand(StatusCommand(), argv).positional[0];
  const Plan plan = ReadPlan(dir);
  int done = 0, failed = 0, interrupted = 0, pending = 0;
  std::vector<std::string> failures;
  for (size_t i = 0; i < plan.size(); ++i) {
    if (plan.Done(i)) {
      ++done;
      continue;
    }
    const std::optional<experiment::PointStatus> st = experiment::ReadPointStatus(plan.PointDir(i));
    const PointState s = st ? st->status : PointState::kPending;
    if (s == PointState::kFailed || s == PointState::kDone) {
      ++failed;
      failures.push_back(plan.Name(i) + ": " + st->error);
    } else if (s == PointState::kInterrupted) {
      ++interrupted;
    } else {
      ++pending;
    }
  }
  fmt::print("mrvs_sweep: {}: {} points: {} done, {} failed, {} interrupted, {} not done\n", dir, plan.size(), done,
             failed, interrupted, pending);
  const std::string job_file = summary::InSweep(dir, summary::SweepFile::kSlurmJob);
  if (fs::exists(job_file)) PrintSlurmJob(job_file);
  for (const auto& f : failures) fmt::print("  failed: {}\n", f);
  std::fflush(stdout);
  return failed > 0 ? 1 : 0;
}

MRVS_SWEEP_COMMAND({/*rank=*/3, StatusCommand, Status});

}  // namespace
}  // namespace mrvs::apps::sweep
