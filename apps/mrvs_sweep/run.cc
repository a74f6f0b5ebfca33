// mrvs_sweep run FILE --out DIR: every point of the sweep resolved and validated, the plan written
// (experiment/sweep_plan.h), then the points run: locally by the pool (local_pool.h), or submitted as one
// Slurm job array.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "local_pool.h"
#include "mrvs/common/error.h"
#include "mrvs/common/folder_lock.h"
#include "mrvs/common/process.h"
#include "mrvs/experiment/sweep.h"
#include "mrvs/experiment/sweep_plan.h"
#include "mrvs/io/json.h"
#include "mrvs/summary/sweep_folder.h"
#include "sweep_common.h"

namespace mrvs::apps::sweep {
namespace {

namespace fs = std::filesystem;
using summary::SweepFile;

/// Where the points run.
enum class Backend { kLocal, kSlurm };
const std::vector<std::pair<std::string, Backend>>& Backends() {
  static const std::vector<std::pair<std::string, Backend>> all = {{"local", Backend::kLocal},
                                                                   {"slurm", Backend::kSlurm}};
  return all;
}
const std::string& BackendName(Backend b) {
  for (const auto& [name, backend] : Backends())
    if (backend == b) return name;
  MRVS_CHECK(false, "BackendName: not a Backend");
  return Backends().front().first;
}

cli::CommandSpec RunCommand() {
  const std::string local = BackendName(Backend::kLocal), slurm = BackendName(Backend::kSlurm);
  cli::CommandSpec c = SweepCommandSpec("run");
  c.summary =
      "Resolves and validates every point of the sweep FILE, then runs them: locally N at once (--jobs), or as\n"
      "one Slurm job array (--backend slurm, which submits DIR/slurm/array.sbatch with sbatch and returns). A\n"
      "point whose folder already holds a complete summary of the same resolved scenario is skipped (--force\n"
      "reruns it). Locally, ends with collect. Locally each of the N slots keeps one camera process up for all\n"
      "its points (mrvs_camera worker), which spares each point the camera's start; with --camera-per-point\n"
      "every point starts its own, as a single mrvs_run does.";
  c.positionals = {{"FILE", "the sweep file (YAML: a base scenario and the values to sweep; docs/SWEEP.md)"}};
  c.flags = {{"out", "DIR", "the sweep's folder (points/, sweep.csv, sweep.html)", /*required=*/true,
              /*non_empty=*/true},
             {"jobs", "N", "points at once, locally (default: the number of cores)", false, true},
             {"force", "", "rerun the points that are done"},
             {"lcm-url", "URL", "the LCM URL of every point (default: LCM's default)", false, true},
             {"camera-per-point", "", "every point starts its own camera process (locally)"},
             {"backend", local + "|" + slurm, "where the points run (default: " + local + ")", false, true},
             {"partition", "P", "the Slurm partition (--backend " + slurm + ")", false, true},
             {"max-parallel", "K", "at most K tasks of the job array at once (--backend " + slurm + ")", false, true},
             {"time", "MIN", "each task's time limit in minutes (--backend " + slurm + ")", false, true}};
  return c;
}

// A value for a bash script, single-quoted.
std::string BashQuoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string NoSbatch() {
  return "--backend " + BackendName(Backend::kSlurm) + " needs sbatch on the PATH (Debian package slurm-client)";
}

int SubmitSlurm(const Plan& plan, const cli::CommandArgs& a, bool force) {
  const std::string sbatch = FindOnPath("sbatch");
  if (sbatch.empty()) throw UserError(NoSbatch());
  const int max_parallel =
      a.values.count("max-parallel") ? PositiveInt("max-parallel", a.Value("max-parallel"), 100000) : 0;
  const int minutes = a.values.count("time") ? PositiveInt("time", a.Value("time"), 525600) : 0;
  const std::string sdir = summary::InSweep(plan.dir, SweepFile::kSlurm);
  fs::create_directories(sdir);
  const std::string dir = fs::absolute(plan.dir).lexically_normal().string();
  std::string script = "#!/bin/bash\n";
  script += "# One array task per point of the sweep in " + dir + " (written by mrvs_sweep run --backend slurm).\n";
  script += "#SBATCH --job-name=mrvs_sweep\n";
  script +=
      fmt::format("#SBATCH --array=0-{}{}\n", plan.size() - 1, max_parallel ? fmt::format("%{}", max_parallel) : "");
  // %a: Slurm's array task id.
  script += "#SBATCH --output=" + summary::InSweep(dir, SweepFile::kSlurmTaskOutput, {{"task", "%a"}}) + "\n";
  script += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  if (a.values.count("partition")) script += "#SBATCH --partition=" + a.Value("partition") + "\n";
  if (minutes) script += fmt::format("#SBATCH --time={}\n", minutes);
  script += "exec " + BashQuoted(SelfDir() + "/mrvs_sweep") + " run-point " + BashQuoted(dir) +
            " \"$SLURM_ARRAY_TASK_ID\"" + (force ? " --force" : "") + "\n";
  const std::string script_path = summary::InSweep(plan.dir, SweepFile::kSlurmScript);
  io::WriteFileAtomic(script_path, script);
  std::string out;
  const ChildProcess r = RunCaptured("sbatch", {sbatch, "--parsable", script_path}, &out);
  if (!r.ok()) throw RunError("sbatch " + r.HowEnded() + (r.last_line.empty() ? "" : ": " + r.last_line));
  std::string job = out.substr(0, out.find_first_of(";\n"));
  if (job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
    throw RunError("sbatch printed no job id: " + out);
  io::WriteFileAtomic(summary::InSweep(plan.dir, SweepFile::kSlurmJob), job + "\n");
  fmt::print("mrvs_sweep: submitted {} points as Slurm job {} ({})\n", plan.size(), job, script_path);
  fmt::print("  follow it: mrvs_sweep status {0}; then: mrvs_sweep collect {0}\n", plan.dir);
  std::fflush(stdout);
  return 0;
}

// The backend and the flags that go with it: UserError for a flag of the other backend.
Backend BackendOf(const cli::CommandArgs& a) {
  const std::string local = BackendName(Backend::kLocal), slurm = BackendName(Backend::kSlurm);
  const std::string name = a.Value("backend", local);
  const auto it = std::find_if(Backends().begin(), Backends().end(), [&](const auto& b) { return b.first == name; });
  if (it == Backends().end()) throw UserError("--backend " + name + ": must be " + local + " or " + slurm);
  const Backend backend = it->second;
  for (const char* f : {"partition", "max-parallel", "time"})
    if (backend == Backend::kLocal && a.values.count(f))
      throw UserError(std::string("--") + f + " is for --backend " + slurm);
  if (backend == Backend::kSlurm && a.values.count("jobs"))
    throw UserError("--jobs is for --backend " + local + " (Slurm: --max-parallel)");
  if (backend == Backend::kSlurm && a.switches.count("camera-per-point"))
    throw UserError("--camera-per-point is for --backend " + local + " (each Slurm task starts its own camera)");
  return backend;
}

int RunSweep(const std::vector<std::string>& argv) {
  const cli::CommandArgs a = cli::ParseCommand(RunCommand(), argv);
  const Backend backend = BackendOf(a);
  const long cores = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  const int jobs = a.values.count("jobs") ? PositiveInt("jobs", a.Value("jobs"), 1024) : static_cast<int>(cores);
  const bool force = a.switches.count("force") > 0;
  const std::string dir = a.Value("out");
  const std::string url = a.Value("lcm-url");

  const auto spec = experiment::LoadSweep(a.positional[0]);
  const auto points = experiment::PlanSweep(spec, dir);  // every point valid, or exit 2 now
  if (backend == Backend::kSlurm && FindOnPath("sbatch").empty()) throw UserError(NoSbatch());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RunError("cannot create the output folder " + dir + ": " + ec.message());
  // One sweep in the folder at a time, held by this process and the pool's processes to the end.
  const FolderLock lock = FolderLock::Take(dir);
  experiment::WritePlan(spec, points, dir, url);
  const Plan plan = ReadPlan(dir);
  if (backend == Backend::kSlurm) return SubmitSlurm(plan, a, force);

  InstallSignals();
  // When the points at once fill the cores, the renderer's own threads (llvmpipe rasterises on one per
  // core by default) only add hand-overs between threads: each camera renders in its own thread. The images
  // are the same on any number of threads (llvmpipe rasterises each tile alike), and a user's own
  // LP_NUM_THREADS is kept.
  if (jobs >= cores && std::getenv("LP_NUM_THREADS") == nullptr) ::setenv("LP_NUM_THREADS", "0", 1);
  // Folders whose names a request line cannot carry (a tab or a newline) get a camera per point.
  const bool warm = !a.switches.count("camera-per-point") && dir.find_first_of("\t\n") == std::string::npos;
  return RunLocalPool(plan, jobs, force, warm, url);
}

MRVS_SWEEP_COMMAND({/*rank=*/0, RunCommand, RunSweep});

}  // namespace
}  // namespace mrvs::apps::sweep
