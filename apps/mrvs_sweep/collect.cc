// mrvs_sweep collect DIR: the sweep's results from its points' folders (experiment/sweep_collect.h), then
// the pages, sweep.html and each point's report.html (report.py).
#include <string>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/experiment/sweep_collect.h"
#include "mrvs/io/page_script.h"
#include "mrvs/summary/sweep_folder.h"
#include "sweep_common.h"

namespace mrvs::apps::sweep {

using summary::SweepFile;

namespace {

cli::CommandSpec CollectCommand() {
  cli::CommandSpec c = SweepCommandSpec("collect");
  c.summary =
      "Writes DIR/sweep.csv (one row per point: swept keys, then metrics), DIR/sweep.json, the plots (each\n"
      "metric against each numeric swept key) and DIR/sweep.html.";
  c.positionals = {{"DIR", "the sweep's folder"}};
  return c;
}

int RunCollect(const std::vector<std::string>& argv) {
  return Collect(cli::ParseCommand(CollectCommand(), argv).positional[0], /*quiet=*/false);
}

MRVS_SWEEP_COMMAND({/*rank=*/2, CollectCommand, RunCollect});

}  // namespace

int Collect(const std::string& dir, bool quiet) {
  const Plan plan = ReadPlan(dir);
  const experiment::CollectReport r = experiment::CollectSweep(dir, plan.doc);
  std::string plot_error = r.plot_error;
  try {  // the pages, sweep.html and each point's report.html (report.py: Python's standard library only)
    io::RunPageScript("report.py", {"sweep", dir});
  } catch (const RunError& e) {
    plot_error += (plot_error.empty() ? "" : "; ") + std::string(e.what());
  }
  if (!quiet) {
    fmt::print("mrvs_sweep: {}: {} points: {} done, {} failed, {} pending\n", dir, plan.size(), r.done, r.failed,
               r.pending);
    fmt::print("  wrote {}, {}{}{}\n", summary::InSweep(dir, SweepFile::kTable), summary::FileName(SweepFile::kPlan),
               r.fig10 ? ", " + summary::FileName(SweepFile::kFig10Table) : "",
               plot_error.empty() ? ", plots and " + summary::FileName(SweepFile::kPage) : "");
  }
  if (!plot_error.empty()) fmt::print("  plots: {}\n", plot_error);
  for (const auto& f : r.failures) fmt::print("  failed: {}\n", f);
  return r.failed > 0 ? 1 : 0;
}

}  // namespace mrvs::apps::sweep
