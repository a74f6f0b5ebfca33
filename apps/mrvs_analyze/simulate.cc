// mrvs_analyze simulate: the exact linear counterpart of a pipeline run of the same scenario
// (pipeline/linear_counterpart.h).
// Writes DIR/errors.csv (t_sec, p_WO_x, p_WO_y, p_WC_x, p_WC_y, e_x, e_y at the arm period, e = p_WO - p_WC),
// DIR/summary.json (the steady-state RMS error over the last base period, exact and from the samples,
// and the transient figures) and DIR/errors.png.
#include <cmath>
#include <string>

#include <fmt/core.h>

#include "control_common.h"
#include "mrvs/control/controller.h"
#include "mrvs/io/json.h"
#include "mrvs/io/plot.h"
#include "mrvs/pipeline/linear_counterpart.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

int Run(const cli::Args& args) {
  const scenario::Scenario s = LoadScenario(args);
  const control::ControllerDesign design = DesignFor(s, s.controller);
  const std::string dir = OutputDir(args, s);
  WriteScenarioFile(dir, args, s);
  const pipeline::LinearCounterpart lin = pipeline::SimulateLinearCounterpart(s, design, dir);
  io::Json sum = lin.ToJson(s, design);
  sum["provenance"] = Provenance(args, s);
  io::WriteJson(dir + "/summary.json", sum);

  fmt::print("{}: {}, exact linear model, {:g} s\n", s.name, control::ControllerTypeName(s.controller.type),
             s.duration_sec);
  fmt::print(
      "steady state (last {:g} s): RMS {:.4g} m (x {:.4g}, y {:.4g}), max {:.4g} m, "
      "max at the rejection points {:.3g} m\n",
      lin.steady_window_sec[1] - lin.steady_window_sec[0], lin.steady_rms_m, lin.steady_rms_x_m, lin.steady_rms_y_m,
      lin.sampled.steady_max_m, lin.steady_max_at_rejection_points_m);
  if (s.output.plots) io::RunPlotScript("simulate_errors.py", {dir});
  fmt::print("wrote {}/errors.csv, summary.json{}\n", dir, s.output.plots ? ", errors.png" : "");
  return 0;
}

MRVS_SUBCOMMAND({"simulate", "the exact linear counterpart of a pipeline run (errors.csv, summary.json)", {}, Run});

}  // namespace
}  // namespace mrvs::apps
