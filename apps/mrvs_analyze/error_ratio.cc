// mrvs_analyze error-ratio (paper Fig. 10): for each order k of analysis.error_ratio_orders, the target
// X_o(t) = sin(k w_0 t) is tracked by a multirate (feedback repetitive) and a single-rate controller, each
// designed for the harmonic k (and the constant when controller.include_constant), from rest, exactly on
// the linear model; E_R(k) of eq (28) is computed from the continuous-time error over
// [t_s, t_s + k T0], t_s = analysis.settle_time_sec. Writes DIR/error_ratio.csv (plain ratios),
// DIR/error_ratio.json and DIR/error_ratio.png (log scale).
#include <cmath>
#include <string>

#include <fmt/core.h>

#include "control_common.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/controller.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/plot.h"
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

int Run(const cli::Args& args) {
  const scenario::Scenario s = LoadScenario(args);
  const std::string dir = OutputDir(args, s);
  WriteScenarioFile(dir, args, s);
  io::CsvWriter csv(dir + "/error_ratio.csv", {"k", "multirate", "single_rate"});
  io::Json rows = io::Json::array();
  fmt::print("{}: E_R(k) of eq (28), t_s = {:g} s, window k T0\n", s.name, s.analysis.settle_time_sec);
  fmt::print("{:>4} {:>14} {:>14} {:>10}\n", "k", "multirate", "single_rate", "ratio");
  for (int k : s.analysis.error_ratio_orders) {
    const double mr = ErFor(s, control::ControllerType::kMultirateFeedbackRepetitive, k);
    const double sr = ErFor(s, control::ControllerType::kSingleRate, k);
    csv.Row({static_cast<double>(k), mr, sr});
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
  if (s.output.plots) io::RunPlotScript("error_ratio.py", {dir});
  fmt::print("wrote {}/error_ratio.csv, error_ratio.json{}\n", dir, s.output.plots ? ", error_ratio.png" : "");
  return 0;
}

MRVS_SUBCOMMAND(
    {"error-ratio", "E_R(k) of eq (28) for the multirate and single-rate controllers (paper Fig. 10)", {}, Run});

}  // namespace
}  // namespace mrvs::apps
