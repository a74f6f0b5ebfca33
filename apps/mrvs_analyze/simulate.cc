// mrvs_analyze simulate: the exact linear counterpart of a pipeline run of the same scenario
// (pipeline/linear_counterpart.h).
// Writes DIR/errors.csv (t_sec, p_WO_x, p_WO_y, p_WC_x, p_WC_y, e_x, e_y at the arm period, e = p_WO - p_WC),
// DIR/summary.json (the steady-state RMS error over the last base period, exact and from the samples,
// and the transient figures) and DIR/errors.svg (the error over the whole run; the last base period with
// the rejection points t = i Ty + nu_k Ty marked).
#include <cmath>
#include <string>

#include <fmt/core.h>

#include "control_common.h"
#include "mrvs/control/controller.h"
#include "mrvs/io/json.h"
#include "mrvs/io/svg_plot.h"
#include "mrvs/pipeline/linear_counterpart.h"
#include "mrvs/summary/compare_figures.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_folder.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

// errors.svg: e_x and e_y over the whole run [mm] (the feedforward controller's switch dotted), and e_x over
// the last base period [um] with its values at the rejection points.
void DrawErrors(const std::string& dir, const scenario::Scenario& s, const pipeline::LinearCounterpart& lin,
                const summary::LinearSummary& sum) {
  const summary::ErrorSamples& e = lin.samples;
  if (e.t_sec.empty()) throw RunError(summary::InRun(dir, summary::RunFile::kErrors) + ": no samples to plot");
  io::PlotFigure f;
  f.title = fmt::format("{}: {}, exact linear model", s.name, control::ControllerTypeName(s.controller.type));
  f.height_px = 720;
  io::PlotAxes whole;
  whole.ylabel = "error [mm]";
  whole.xlabel = "t [s]";
  for (const bool x : {true, false}) {
    io::PlotSeries line;
    line.x = e.t_sec;
    for (const double v : x ? e.e_x : e.e_y) line.y.push_back(1e3 * v);
    line.label = x ? "Xo - Xc" : "Yo - Yc";
    line.color = x ? io::palette::kPipeline : io::palette::kLinear;
    line.width = 0.9;
    whole.series.push_back(std::move(line));
  }
  if (lin.switch_instant_sec) {
    whole.vlines.push_back(*lin.switch_instant_sec);
    whole.vline_label = "switch";
  }
  whole.legend = true;
  whole.legend_corner = io::PlotAxes::Corner::kBest;
  const summary::SummaryTiming& timing = sum.timing;
  const double t_end = e.t_sec.back(), from = t_end - s.controller.base_period_sec;
  io::PlotAxes steady;
  steady.ylabel = "Xo - Xc [um]";
  steady.title = fmt::format("steady state (last base period), RMS |e| = {:.3g} um", 1e6 * lin.steady_rms_m);
  steady.xlabel = "t [s]";
  io::PlotSeries last;
  for (size_t i = 0; i < e.t_sec.size(); ++i)
    if (e.t_sec[i] >= from - 1e-9) {
      last.x.push_back(e.t_sec[i]);
      last.y.push_back(1e6 * e.e_x[i]);
    }
  last.label = "Xo - Xc";
  last.color = io::palette::kPipeline;
  steady.series.push_back(std::move(last));
  io::PlotSeries marks;
  for (const double tk : summary::RejectionPoints(timing, from, t_end)) {
    marks.x.push_back(tk);
    marks.y.push_back(1e6 * summary::InterpolateAt(e.t_sec, e.e_x, tk));
  }
  marks.style = io::PlotSeries::Style::kCircles;
  marks.color = io::palette::kMarks;
  marks.label = fmt::format("rejection points t = i Ty + nu_k Ty (M = {})", timing.nu.size());
  if (!marks.x.empty()) steady.series.push_back(std::move(marks));
  steady.zero_line = true;
  steady.legend = true;
  steady.legend_corner = io::PlotAxes::Corner::kBest;
  f.axes = {std::move(whole), std::move(steady)};
  f.share_x = false;  // the whole run above, its last base period below
  io::WriteSvgFigure(summary::InRun(dir, summary::RunFile::kErrorsFigure), f);
}

int Run(const cli::Args& args) {
  const scenario::Scenario s = LoadScenario(args);
  const control::ControllerDesign design = DesignFor(s, s.controller);
  const std::string dir = OutputDir(args, s);
  WriteScenarioFile(dir, args, s);
  const pipeline::LinearCounterpart lin = pipeline::SimulateLinearCounterpart(s, design, dir);
  summary::LinearSummary sum = lin.Summary(s, design);
  sum.provenance = Provenance(args, s);
  io::WriteJson(summary::InRun(dir, summary::RunFile::kSummary), sum.ToJson());

  fmt::print("{}: {}, exact linear model, {:g} s\n", s.name, control::ControllerTypeName(s.controller.type),
             s.duration_sec);
  fmt::print(
      "steady state (last {:g} s): RMS {:.4g} m (x {:.4g}, y {:.4g}), max {:.4g} m, "
      "max at the rejection points {:.3g} m\n",
      lin.steady_window_sec[1] - lin.steady_window_sec[0], lin.steady_rms_m, lin.steady_rms_x_m, lin.steady_rms_y_m,
      lin.sampled.steady_max_m, lin.steady_max_at_rejection_points_m);
  if (s.output.plots) DrawErrors(dir, s, lin, sum);
  fmt::print("wrote {}/errors.csv, summary.json{}\n", dir, s.output.plots ? ", errors.svg" : "");
  return 0;
}

MRVS_SUBCOMMAND({"simulate", "the exact linear counterpart of a pipeline run (errors.csv, summary.json)", {}, Run});

}  // namespace
}  // namespace mrvs::apps
