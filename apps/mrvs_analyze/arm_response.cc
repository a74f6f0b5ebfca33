// mrvs_analyze arm-response: how well eq (26) and the exact sampled model of the 1 ms inner loop describe
// the simulated arm (nonlinear dynamics, joint DOB, workspace PD at the arm period), measured by
// correlation over one period of a small odd multisine command, lines from 0.1 Hz to the Nyquist frequency
// of Tu (docs/ARM.md). Writes DIR/arm_response.csv (the scenario's arm), DIR/arm_response_cases.csv (the same
// for 20 % inertia and payload mismatch, with and without the observer), DIR/arm_response.json and
// DIR/arm_response.svg.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/core.h>

#include "mrvs/arm/inner_loop_model.h"
#include "mrvs/arm/response.h"
#include "mrvs/arm/simulator.h"
#include "mrvs/common/format.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/svg_plot.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

constexpr double kMinFrequencyHz = 0.1;
constexpr int kPoints = 40;  // test frequencies per axis, log-spaced
constexpr double kBoundUpToHz = 10.0;
constexpr double kBoundGainDb = 0.5;
constexpr double kBoundPhaseDeg = 5.0;

double GainDb(std::complex<double> g) { return 20.0 * std::log10(std::abs(g)); }

// Phases of one axis's rows (in order of frequency), unwrapped from the lowest frequency on.
std::vector<double> UnwrappedPhaseDeg(const std::vector<std::complex<double>>& g) {
  std::vector<double> out;
  for (const auto& x : g) {
    double p = std::arg(x) * 180.0 / M_PI;
    if (!out.empty()) p -= 360.0 * std::round((p - out.back()) / 360.0);
    out.push_back(p);
  }
  return out;
}

struct Columns {
  std::vector<double> freq, axis, gain, phase, model_gain, model_phase, sampled_gain, sampled_phase, cross;
};

Columns ToColumns(const std::vector<arm::ResponseRow>& rows) {
  Columns c;
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<std::complex<double>> m, e, s;
    for (const auto& r : rows) {
      if (r.axis != axis) continue;
      c.freq.push_back(r.freq_hz);
      c.axis.push_back(axis);
      c.gain.push_back(GainDb(r.measured));
      c.model_gain.push_back(GainDb(r.eq26));
      c.sampled_gain.push_back(GainDb(r.sampled));
      c.cross.push_back(GainDb(r.cross + 1e-300));
      m.push_back(r.measured);
      e.push_back(r.eq26);
      s.push_back(r.sampled);
    }
    for (double p : UnwrappedPhaseDeg(m)) c.phase.push_back(p);
    for (double p : UnwrappedPhaseDeg(e)) c.model_phase.push_back(p);
    for (double p : UnwrappedPhaseDeg(s)) c.sampled_phase.push_back(p);
  }
  return c;
}

const std::vector<std::string> kColumns = {
    "freq_hz",           "axis",         "gain_db", "phase_deg", "model_gain_db", "model_phase_deg", "sampled_gain_db",
    "sampled_phase_deg", "cross_gain_db"};

io::Json MatchJson(const arm::MatchSummary& m) {
  io::Json j = io::Json::object();
  j["max_gain_error_db"] = m.max_gain_error_db;
  j["max_phase_error_deg"] = m.max_phase_error_deg;
  return j;
}

io::Json AxisModelJson(const arm::AxisModel& m) {
  io::Json j = io::Json::object();
  j["period_sec"] = m.period_sec;
  io::Json a = io::Json::array();
  for (int i = 0; i < m.A.rows(); ++i) a.push_back(io::Json::array({m.A(i, 0), m.A(i, 1)}));
  j["A"] = a;
  j["b"] = io::Json::array({m.b(0), m.b(1)});
  j["c"] = io::Json::array({m.c(0), m.c(1)});
  return j;
}

// DIR/arm_response.svg: left, gain and phase of each axis (measured, eq (26), the sampled 1 ms model);
// right, the error of measured against eq (26) for every case, with the bound (0.5 dB and 5 deg up to
// 10 Hz).
io::PlotFigure ResponseFigure(const scenario::Scenario& s, double h, const std::vector<arm::ResponseCase>& cases,
                              const std::vector<std::vector<arm::ResponseRow>>& measured) {
  io::PlotFigure f;
  f.width_px = 1430;
  f.height_px = 880;
  f.columns = 2;
  f.xlabel = "frequency [Hz]";
  f.axes.resize(4);
  io::PlotAxes &gain = f.axes[0], &gain_error = f.axes[1], &phase = f.axes[2], &phase_error = f.axes[3];
  for (io::PlotAxes* a : {&gain, &gain_error, &phase, &phase_error}) a->log_x = true;
  gain.title = fmt::format("{}: x_c / x_c^ref, arm period {:g} ms", s.name, h * 1e3);
  gain.ylabel = "gain [dB]";
  phase.ylabel = "phase [deg]";
  gain_error.title = "cases: with the observer (solid), without (dashed); dots: Y";
  gain_error.ylabel = "measured - eq (26) gain [dB]";
  phase_error.ylabel = "measured - eq (26) phase [deg]";
  gain.legend = gain_error.legend = true;
  gain.legend_corner = gain_error.legend_corner = io::PlotAxes::Corner::kBest;  // clear of the curves and bounds
  const auto series = [](std::vector<double> x, std::vector<double> y, std::string label, const char* color,
                         io::PlotSeries::Style style) {
    io::PlotSeries p;
    p.x = std::move(x);
    p.y = std::move(y);
    p.label = std::move(label);
    p.color = color;
    p.style = style;
    return p;
  };
  using Style = io::PlotSeries::Style;
  double f_lo = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    const Columns c = ToColumns(measured[i]);
    if (!c.freq.empty()) f_lo = f_lo > 0 ? std::min(f_lo, c.freq.front()) : c.freq.front();
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double> fr, g, p, mg, mp, sg, sp, ge, pe;
      for (size_t k = 0; k < c.freq.size(); ++k) {
        if (c.axis[k] != axis) continue;
        fr.push_back(c.freq[k]);
        g.push_back(c.gain[k]);
        p.push_back(c.phase[k]);
        mg.push_back(c.model_gain[k]);
        mp.push_back(c.model_phase[k]);
        sg.push_back(c.sampled_gain[k]);
        sp.push_back(c.sampled_phase[k]);
        ge.push_back(c.gain[k] - c.model_gain[k]);
        pe.push_back(c.phase[k] - c.model_phase[k]);
      }
      const char* xy = axis == 0 ? "X" : "Y";
      if (cases[i].name == "as_configured") {
        const char* color = io::palette::Cycle(static_cast<size_t>(axis));
        const char* sampled_color = axis == 0 ? "#808080" : "black";
        gain.series.push_back(series(fr, g, fmt::format("{}: measured (simulated arm)", xy), color, Style::kDots));
        gain.series.push_back(series(fr, mg, fmt::format("{}: eq (26)", xy), color, Style::kLine));
        gain.series.push_back(series(fr, sg, fmt::format("{}: sampled 1 ms model", xy), sampled_color, Style::kDashed));
        phase.series.push_back(series(fr, p, "", color, Style::kDots));
        phase.series.push_back(series(fr, mp, "", color, Style::kLine));
        phase.series.push_back(series(fr, sp, "", sampled_color, Style::kDashed));
      }
      const bool no_dob =
          cases[i].name.size() >= 7 && cases[i].name.compare(cases[i].name.size() - 7, 7, "_no_dob") == 0;
      const Style style = no_dob ? Style::kDashed : Style::kLine;
      const char* color = io::palette::Cycle(i / 2);
      io::PlotSeries e = series(fr, ge, axis == 0 ? cases[i].name : "", color, style);
      e.dots = axis == 1;
      gain_error.series.push_back(e);
      e = series(fr, pe, "", color, style);
      e.dots = axis == 1;
      phase_error.series.push_back(e);
    }
  }
  // The bound, up to 10 Hz.
  for (auto [a, b] : {std::pair<io::PlotAxes*, double>{&gain_error, kBoundGainDb}, {&phase_error, kBoundPhaseDeg}}) {
    for (const double y : {-b, b}) a->series.push_back(series({f_lo, kBoundUpToHz}, {y, y}, "", "red", Style::kLine));
    a->series.back().label = "";
    a->vlines = {kBoundUpToHz};
    a->vline_color = "red";
  }
  return f;
}

// Each case's rows, both axes. The cases' axes are independent simulations: measured on every core, then
// put in their order.
std::vector<std::vector<arm::ResponseRow>> MeasureCases(const scenario::Scenario& s,
                                                        const std::vector<arm::ResponseCase>& all_cases,
                                                        const arm::Multisine& signal,
                                                        const arm::ResponseOptions& options) {
  const double h = s.timing.arm_period_sec;
  std::vector<std::vector<arm::ResponseRow>> per_axis(2 * all_cases.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next++) < per_axis.size();)
      per_axis[i] = arm::MeasureResponseRows(all_cases[i / 2].params, h, s.plant.kp, s.plant.kd,
                                             static_cast<int>(i % 2), signal, options);
  };
  const size_t n_threads = std::clamp<size_t>(std::thread::hardware_concurrency(), 1, per_axis.size());
  std::vector<std::thread> pool;
  for (size_t t = 1; t < n_threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  std::vector<std::vector<arm::ResponseRow>> measured(all_cases.size());
  for (size_t i = 0; i < all_cases.size(); ++i) {
    measured[i] = per_axis[2 * i];
    measured[i].insert(measured[i].end(), per_axis[2 * i + 1].begin(), per_axis[2 * i + 1].end());
  }
  return measured;
}

int Run(const cli::Args& args) {
  const scenario::Scenario s = LoadScenario(args);
  const std::string dir = OutputDir(args, s);
  WriteScenarioFile(dir, args, s);
  const double h = s.timing.arm_period_sec;
  const double f_max = 1.0 / (2.0 * s.timing.input_period_sec);  // Nyquist frequency of Tu
  const arm::ResponseOptions options;
  const arm::Multisine signal = arm::MakeMultisine(h, kMinFrequencyHz, f_max, kPoints, options);

  io::CsvWriter main_csv(dir + "/arm_response.csv", kColumns);
  std::vector<std::string> case_columns = kColumns;
  case_columns.insert(case_columns.begin(), "case");
  io::CsvWriter cases_csv(dir + "/arm_response_cases.csv", case_columns);

  io::Json cases = io::Json::array();
  fmt::print("arm response of {}: h = {} s, an odd multisine of {} lines per axis from {} Hz to {} Hz\n", s.name,
             FormatDouble(h), signal.harmonics.size(), FormatDouble(signal.freq_hz(0, h)),
             FormatDouble(signal.freq_hz(signal.harmonics.size() - 1, h)));
  fmt::print("{:<28} {:>21} {:>21} {:>21}\n", "case", "vs eq (26) <= 10 Hz", "vs sampled <= 10 Hz",
             "vs sampled <= Nyq.");
  const std::vector<arm::ResponseCase> all_cases = arm::RobustnessCases(s.arm);
  const std::vector<std::vector<arm::ResponseRow>> measured = MeasureCases(s, all_cases, signal, options);
  for (size_t case_index = 0; case_index < all_cases.size(); ++case_index) {
    const arm::ResponseCase& c = all_cases[case_index];
    const std::vector<arm::ResponseRow>& rows = measured[case_index];
    const Columns col = ToColumns(rows);
    for (size_t i = 0; i < col.freq.size(); ++i) {
      const std::vector<double> v = {col.freq[i],         col.axis[i],          col.gain[i],
                                     col.phase[i],        col.model_gain[i],    col.model_phase[i],
                                     col.sampled_gain[i], col.sampled_phase[i], col.cross[i]};
      if (c.name == "as_configured") main_csv.Row(v);
      std::vector<std::string> cells = {c.name};
      for (double x : v) cells.push_back(FormatDouble(x));
      cases_csv.TextRow(cells);
    }
    const arm::MatchSummary eq26_lo = arm::Match(rows, arm::ModelKind::kEq26, kBoundUpToHz);
    const arm::MatchSummary eq26_all = arm::Match(rows, arm::ModelKind::kEq26, f_max);
    const arm::MatchSummary sampled_lo = arm::Match(rows, arm::ModelKind::kSampled, kBoundUpToHz);
    const arm::MatchSummary sampled_all = arm::Match(rows, arm::ModelKind::kSampled, f_max);
    int64_t saturated = 0, singular = 0;  // of the two runs (one per axis; each row holds its run's)
    for (size_t i = 0; i < rows.size(); ++i) {
      if (i > 0 && rows[i].axis == rows[i - 1].axis) continue;
      saturated += rows[i].saturated_steps;
      singular += rows[i].near_singular_steps;
    }
    const bool meets = eq26_lo.max_gain_error_db <= kBoundGainDb && eq26_lo.max_phase_error_deg <= kBoundPhaseDeg;
    io::Json j = io::Json::object();
    j["name"] = c.name;
    j["dob_enabled"] = c.params.dob_enabled;
    j["nominal_inertia_scale"] = c.params.nominal_inertia_scale;
    j["payload_kg"] = c.params.payload_kg;
    j["eq26_up_to_10_hz"] = MatchJson(eq26_lo);
    j["eq26_up_to_nyquist"] = MatchJson(eq26_all);
    j["sampled_up_to_10_hz"] = MatchJson(sampled_lo);
    j["sampled_up_to_nyquist"] = MatchJson(sampled_all);
    j["max_cross_coupling_db"] = eq26_all.max_cross_db;
    j["meets_eq26_bound"] = meets;
    j["saturated_steps"] = static_cast<long long>(saturated);
    j["near_singular_steps"] = static_cast<long long>(singular);
    cases.push_back(j);
    auto cell = [](const arm::MatchSummary& m) {
      // '>': a NaN or an infinity is right-aligned too (fmt 9 left-aligns them unless told).
      return fmt::format("{:>7.3f} dB {:>6.2f} deg", m.max_gain_error_db, m.max_phase_error_deg);
    };
    fmt::print("{:<28} {:>21} {:>21} {:>21}{}\n", c.name, cell(eq26_lo), cell(sampled_lo), cell(sampled_all),
               meets ? "" : "  (misses the eq (26) bound)");
  }
  main_csv.Close();
  cases_csv.Close();

  io::Json root = io::Json::object();
  root["scenario"] = s.name;
  root["provenance"] = Provenance(args, s);
  root["arm_period_sec"] = h;
  root["input_period_sec"] = s.timing.input_period_sec;
  root["nyquist_hz"] = f_max;
  root["min_frequency_hz"] = kMinFrequencyHz;
  root["amplitude_m"] = options.amplitude_m;
  io::Json ms = io::Json::object();
  ms["window_steps"] = signal.window_steps;
  ms["settle_sec"] = options.settle_sec;
  ms["component_amplitude_m"] = signal.component_amplitude_m;
  io::Json harmonics = io::Json::array(), freqs = io::Json::array(), phases = io::Json::array();
  for (size_t i = 0; i < signal.harmonics.size(); ++i) {
    harmonics.push_back(signal.harmonics[i]);
    freqs.push_back(signal.freq_hz(i, h));
    phases.push_back(signal.phases[i]);
  }
  ms["harmonics"] = harmonics;
  ms["frequencies_hz"] = freqs;
  ms["phases_rad"] = phases;
  root["multisine"] = ms;
  root["eq26"] = io::Json{{"kp", s.plant.kp}, {"kd", s.plant.kd}};
  io::Json bound = io::Json::object();
  bound["up_to_hz"] = kBoundUpToHz;
  bound["gain_db"] = kBoundGainDb;
  bound["phase_deg"] = kBoundPhaseDeg;
  root["bound"] = bound;
  io::Json models = io::Json::array();
  for (int axis = 0; axis < 2; ++axis) models.push_back(AxisModelJson(arm::SampledInnerLoopAxisModel(s.arm, h, axis)));
  root["sampled_inner_loop_model"] = models;
  root["cases"] = cases;
  io::WriteJson(dir + "/arm_response.json", root);

  if (s.output.plots) io::WriteSvgFigure(dir + "/arm_response.svg", ResponseFigure(s, h, all_cases, measured));
  fmt::print("wrote {}/arm_response.csv, arm_response_cases.csv, arm_response.json{}\n", dir,
             s.output.plots ? ", arm_response.svg" : "");
  return 0;
}

MRVS_SUBCOMMAND({"arm-response",
                 "frequency response of the simulated arm against eq (26) and the sampled inner-loop model",
                 {},
                 Run});

}  // namespace
}  // namespace mrvs::apps
