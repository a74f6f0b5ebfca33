// mrvs_analyze error-ratio (paper Fig. 10): for each order k of analysis.error_ratio_orders, the target
// X_o(t) = sin(k w_0 t) is tracked by a multirate (feedback repetitive) and a single-rate controller, each
// designed for the harmonic k (and the constant when controller.include_constant), from rest, exactly on
// the linear model; E_R(k) of eq (28) is computed from the continuous-time error over
// [t_s, t_s + k T0], t_s = analysis.settle_time_sec. Writes DIR/error_ratio.csv (plain ratios),
// DIR/error_ratio.json and DIR/error_ratio.svg (log scale).
#include <cmath>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "control_common.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/controller.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/svg_plot.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

double ErFor(const scenario::Scenario& s, control::ControllerType type, int k) {
  control::ControllerParams c = WithType(s, type);
  c.harmonics = {k};
  auto ctrl = control::MakeController(DesignFor(s, c));
  const double T0 = s.controller.base_period_sec;
  return control::ErrorRatio(s.plant, ctrl.get(), k * 2.0 * M_PI / T0, s.analysis.settle_time_sec, k * T0);
}

// error_ratio.svg: E_R(k) of both controllers on a logarithmic axis.
void DrawErrorRatio(const std::string& dir, const scenario::Scenario& s, const std::vector<double>& k,
                    const std::vector<double>& mr, const std::vector<double>& sr) {
  io::PlotAxes a;
  a.log_y = true;
  a.ylabel = "E_R(k)";
  io::PlotSeries m, r;
  m.x = r.x = k;
  m.y = mr;
  r.y = sr;
  m.label = "multirate (feedback repetitive, N = " +
            std::to_string(static_cast<int>(std::lround(s.timing.output_period_sec / s.timing.input_period_sec))) + ")";
  r.label = "single rate";
  m.color = io::palette::kPipeline;  // the multirate controller
  r.color = io::palette::kLinear;    // the single-rate one
  m.dots = r.dots = true;
  m.width = r.width = 1.3;
  r.style = io::PlotSeries::Style::kDashed;
  a.series = {m, r};
  a.legend = true;
  a.legend_corner = io::PlotAxes::Corner::kBest;
  io::PlotFigure f;
  f.title = fmt::format("{}: E_R(k), t_s = {:g} s", s.name, s.analysis.settle_time_sec);
  f.xlabel = "order k of the disturbance, X_o = sin(k w0 t)";
  f.width_px = 800;
  f.height_px = 520;
  f.axes.push_back(std::move(a));
  io::WriteSvgFigure(dir + "/error_ratio.svg", f);
}

int Run(const cli::Args& args) {
  const scenario::Scenario s = LoadScenario(args);
  const std::string dir = OutputDir(args, s);
  WriteScenarioFile(dir, args, s);
  io::CsvWriter csv(dir + "/error_ratio.csv", {"k", "multirate", "single_rate"});
  io::Json rows = io::Json::array();
  fmt::print("{}: E_R(k) of eq (28), t_s = {:g} s, window k T0\n", s.name, s.analysis.settle_time_sec);
  fmt::print("{:>4} {:>14} {:>14} {:>10}\n", "k", "multirate", "single_rate", "ratio");
  std::vector<double> ks, mrs, srs;
  for (int k : s.analysis.error_ratio_orders) {
    const double mr = ErFor(s, control::ControllerType::kMultirateFeedbackRepetitive, k);
    const double sr = ErFor(s, control::ControllerType::kSingleRate, k);
    csv.Row({static_cast<double>(k), mr, sr});
    ks.push_back(k);
    mrs.push_back(mr);
    srs.push_back(sr);
    rows.push_back(io::Json{{"k", k}, {"multirate", mr}, {"single_rate", sr}});
    // '>': a NaN or an infinity is right-aligned too (fmt 9 left-aligns them unless told).
    fmt::print("{:4} {:>14.6e} {:>14.6e} {:>10.3g}\n", k, mr, sr, sr / mr);
  }
  csv.Close();
  io::Json root = io::Json::object();
  root["scenario"] = s.name;
  root["scenario_file"] = s.file;
  root["scenario_hash"] = s.resolved_hash;
  root["provenance"] = Provenance(args, s);
  root["settle_time_sec"] = s.analysis.settle_time_sec;
  root["base_period_sec"] = s.controller.base_period_sec;
  root["multirate_controller"] = "multirate_feedback_repetitive";
  root["rows"] = rows;
  io::WriteJson(dir + "/error_ratio.json", root);
  if (s.output.plots) DrawErrorRatio(dir, s, ks, mrs, srs);
  fmt::print("wrote {}/error_ratio.csv, error_ratio.json{}\n", dir, s.output.plots ? ", error_ratio.svg" : "");
  return 0;
}

MRVS_SUBCOMMAND(
    {"error-ratio", "E_R(k) of eq (28) for the multirate and single-rate controllers (paper Fig. 10)", {}, Run});

}  // namespace
}  // namespace mrvs::apps
