// mrvs_analyze frequency-response (paper Fig. 8): S and T of the feedback repetitive, the feedforward
// repetitive (its loop is C2's) and the single-rate repetitive controllers of the scenario, at the
// sampling instants of the lifted loop: for a target motion X_o(t) = e^{j w t}, in steady state,
// e(i Ty) = S X_o(i Ty) and X_c(i Ty) = T X_o(i Ty), S + T = 1 (docs/CONTROL.md).
// Writes DIR/frequency_response.csv (dB, log-spaced up to the Nyquist frequency of Ty, plus the modelled
// harmonic frequencies), DIR/frequency_response.json (peaks and the values at the harmonics) and
// DIR/frequency_response.svg (the three designs side by side, |S| and |T| in dB).
#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "control_common.h"
#include "mrvs/control/analysis.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/svg_plot.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

double Db(std::complex<double> x) { return 20.0 * std::log10(std::max(std::abs(x), 1e-300)); }

struct Curve {
  const char* key;
  control::LiftedLoop loop;
  double peak_s_db = -1e300, peak_s_hz = 0.0, peak_t_db = -1e300, peak_t_hz = 0.0;
};

// frequency_response.svg: per design, |S| and |T| [dB, clipped at -80] on a logarithmic frequency axis up
// to the Nyquist frequency, the modelled harmonics dotted.
void DrawFrequencyResponse(const std::string& dir, const scenario::Scenario& s, const std::vector<double>& grid,
                           const std::vector<std::vector<double>>& rows, const std::vector<double>& harmonic_hz,
                           double nyquist_hz) {
  const char* titles[] = {"(a) feedback repetitive", "(b) feedforward repetitive (C2)", "(c) single-rate repetitive"};
  io::PlotFigure f;
  f.title = s.name + ": S = e / X_o, T = X_c / X_o at t = i Ty (dotted: modelled harmonics)";
  f.xlabel = "frequency [Hz]";
  f.width_px = 1500;
  f.height_px = 500;
  f.columns = 3;
  for (size_t c = 0; c < 3; ++c) {
    io::PlotAxes a;
    a.title = titles[c];
    a.log_x = true;
    a.x_lo = grid.front();
    a.x_hi = nyquist_hz;
    a.y_lo = -80;
    a.y_hi = 30;
    if (c == 0) a.ylabel = "gain [dB] (clipped at -80)";
    for (const bool sens : {true, false}) {
      io::PlotSeries l;
      l.x = grid;
      for (const auto& row : rows) l.y.push_back(std::max(row[1 + 2 * c + (sens ? 0 : 1)], -80.0));
      l.label = sens ? "S" : "T";
      l.color = io::palette::Cycle(sens ? 0 : 1);
      l.style = sens ? io::PlotSeries::Style::kLine : io::PlotSeries::Style::kDashed;
      l.width = 1.2;
      a.series.push_back(std::move(l));
    }
    a.vlines = harmonic_hz;
    a.vline_color = "grey";
    a.zero_line = true;
    a.legend = true;
    a.legend_corner = io::PlotAxes::Corner::kLowerRight;
    f.axes.push_back(std::move(a));
  }
  io::WriteSvgFigure(dir + "/frequency_response.svg", f);
}

int Run(const cli::Args& args) {
  const scenario::Scenario s = LoadScenario(args);
  using control::ControllerType;
  std::vector<Curve> curves;
  curves.push_back({"feedback", control::CloseLoop(
                                    s.plant, DesignFor(s, WithType(s, ControllerType::kMultirateFeedbackRepetitive)))});
  curves.push_back(
      {"feedforward",
       control::CloseLoop(s.plant, DesignFor(s, WithType(s, ControllerType::kMultirateFeedforwardRepetitive)))});
  curves.push_back(
      {"single_rate", control::CloseLoop(s.plant, DesignFor(s, WithType(s, ControllerType::kSingleRate)))});
  const std::string dir = OutputDir(args, s);
  WriteScenarioFile(dir, args, s);

  const double Ty = s.timing.output_period_sec, T0 = s.controller.base_period_sec;
  const double nyquist_hz = 1.0 / (2.0 * Ty);
  std::vector<double> harmonic_hz;
  for (int k : s.controller.harmonics) harmonic_hz.push_back(k / T0);
  const std::vector<double> grid =
      FrequencyGrid(s.analysis.min_frequency_hz, nyquist_hz, s.analysis.frequency_points, harmonic_hz);

  io::CsvWriter csv(dir + "/frequency_response.csv", {"freq_hz", "S_feedback_db", "T_feedback_db", "S_feedforward_db",
                                                      "T_feedforward_db", "S_single_rate_db", "T_single_rate_db"});
  std::vector<std::vector<double>> rows;
  for (double f : grid) {
    std::vector<double> row = {f};
    for (Curve& c : curves) {
      const control::FrequencyPoint p = control::EvaluateLoop(c.loop, f);
      const double sdb = Db(p.S), tdb = Db(p.T);
      row.push_back(sdb);
      row.push_back(tdb);
      if (sdb > c.peak_s_db) c.peak_s_db = sdb, c.peak_s_hz = f;
      if (tdb > c.peak_t_db) c.peak_t_db = tdb, c.peak_t_hz = f;
    }
    csv.Row(row);
    rows.push_back(std::move(row));
  }
  csv.Close();

  io::Json root = io::Json::object();
  root["scenario"] = s.name;
  root["scenario_file"] = s.file;
  root["scenario_hash"] = s.resolved_hash;
  root["provenance"] = Provenance(args, s);
  root["definition"] = "S = e / X_o and T = X_c / X_o at t = i Ty in steady state for X_o = exp(j w t)";
  root["nyquist_hz"] = nyquist_hz;
  root["points"] = static_cast<int>(grid.size());
  io::Json h = io::Json::array();
  for (int k : s.controller.harmonics) h.push_back(k);
  root["harmonics"] = h;
  root["base_period_sec"] = T0;
  fmt::print("{}: S and T at the sampling instants, {} frequencies up to {:g} Hz\n", s.name, grid.size(), nyquist_hz);
  fmt::print("{:<12} {:>22} {:>22} {}\n", "design", "peak |S|", "peak |T|", "|S| at the harmonics [dB]");
  for (const Curve& c : curves) {
    io::Json j = io::Json::object();
    j["peak_S_db"] = c.peak_s_db;
    j["peak_S_hz"] = c.peak_s_hz;
    j["peak_T_db"] = c.peak_t_db;
    j["peak_T_hz"] = c.peak_t_hz;
    io::Json at = io::Json::array();
    std::string line;
    for (double f : harmonic_hz) {
      const double db = Db(control::EvaluateLoop(c.loop, f).S);
      at.push_back(io::Json{{"freq_hz", f}, {"S_db", db}});
      fmt::format_to(std::back_inserter(line), " {:.0f}", db);
    }
    j["S_at_harmonics"] = at;
    root[c.key] = j;
    // '>': a NaN or an infinity is right-aligned too (fmt 9 left-aligns them unless told).
    fmt::print("{:<12} {:>8.2f} dB at {:>6.3f} Hz {:>8.2f} dB at {:>6.3f} Hz {}\n", c.key, c.peak_s_db, c.peak_s_hz,
               c.peak_t_db, c.peak_t_hz, line);
  }
  io::WriteJson(dir + "/frequency_response.json", root);
  if (s.output.plots) DrawFrequencyResponse(dir, s, grid, rows, harmonic_hz, nyquist_hz);
  fmt::print("wrote {}/frequency_response.csv, frequency_response.json{}\n", dir,
             s.output.plots ? ", frequency_response.svg" : "");
  return 0;
}

MRVS_SUBCOMMAND(
    {"frequency-response", "S and T of the feedback, feedforward and single-rate designs (paper Fig. 8)", {}, Run});

}  // namespace
}  // namespace mrvs::apps
