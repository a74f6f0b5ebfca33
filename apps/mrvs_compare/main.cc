// mrvs_compare: compares finished run folders (made by mrvs_run) of the same timing.
//   mrvs_compare RUN_DIR RUN_DIR... --out DIR [--labels a,b,...] [--no-plots]
// Reads each run's summary.json, errors.csv (and scenario.yaml's duration_sec), refuses runs whose time
// axes differ, and writes DIR/compare.csv (one row per metric, one column per run), DIR/compare.json, the
// overlays of the runs' errors (summary/compare_figures.h, SVG drawn here: compare_errors.svg over the whole
// run and compare_steady.svg over the last base period, as the paper's Fig. 9) and DIR/compare.html
// (scripts/plot/report.py compare DIR), and prints the table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/page_script.h"
#include "mrvs/summary/compare_figures.h"
#include "mrvs/summary/compare_summary.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"
#include "mrvs/summary/sweep_folder.h"

namespace {

namespace fs = std::filesystem;
using mrvs::RunError;
using mrvs::UserError;
using mrvs::io::Json;
using mrvs::summary::ErrorMetrics;
using mrvs::summary::LoopFigures;
using mrvs::summary::RunSummary;
using mrvs::summary::SummaryTiming;

// The command's arguments, options and help, from one definition (common/cli.h).
mrvs::cli::CommandSpec Command() {
  mrvs::cli::CommandSpec c;
  c.app = "mrvs_compare";
  c.summary =
      "Compares two or more finished run folders of mrvs_run (each holds summary.json and errors.csv). The runs\n"
      "must share their time axis: the same Ty, Tu, arm period, Td and duration (else exit 2, naming the two\n"
      "runs and the values).";
  c.positionals = {{"RUN_DIR", "a finished run folder (at least two)", /*repeated=*/true}};
  c.flags = {{"out", "DIR", "output folder (created)", /*required=*/true, /*non_empty=*/true},
             {"labels", "A,B,...",
              "one non-empty, unique label per run, in order (default: each run's scenario name, with its "
              "folder's name where two are equal)",
              false, /*non_empty=*/true},
             {"no-plots", "", "no overlays (the CSV, JSON and page only)"}};
  c.details =
      "writes  DIR/compare.csv         one row per metric (SI units, as summary.json), one column per run\n"
      "        DIR/compare.json        the runs (label, folder, scenario, controller, hash) and the metrics\n"
      "        DIR/compare_errors.svg  e_x and e_y of every run over the whole run (paper Fig. 9)\n"
      "        DIR/compare_steady.svg  the same over the last base period T0 (steady state)\n"
      "        DIR/compare.html        the page: table, plots, links to each run's report.html\n"
      "and prints the table (lengths in mm).\n"
      "\n"
      "exit codes: 0 success, 2 bad usage or a folder that is not a run folder or runs of different timing,\n"
      "1 failure while running (an unwritable output folder)\n";
  return c;
}

struct Options {
  std::vector<std::string> dirs;
  std::string out;
  std::string labels;
  bool has_labels = false;
  bool no_plots = false;
};

Options ParseArgs(const std::vector<std::string>& argv) {
  const mrvs::cli::CommandArgs a = mrvs::cli::ParseCommand(Command(), argv);
  Options o;
  o.dirs = a.positional;
  o.out = a.Value("out");
  o.has_labels = a.values.count("labels") > 0;
  o.labels = a.Value("labels");
  o.no_plots = a.switches.count("no-plots") > 0;
  if (o.dirs.size() < 2)
    throw UserError(fmt::format("at least two run folders are needed, {} given; see --help", o.dirs.size()));
  return o;
}

struct RunInfo {
  std::string dir;      // as given
  std::string abs_dir;  // absolute, normalised
  std::string label;
  RunSummary summary;                  // with the frame loop's figures (ReadRun refuses a run without them)
  double t_first = 0, t_last = 0;      // errors.csv's time span
  double duration_sec = std::nan("");  // scenario.yaml's duration_sec; NaN when not readable

  const LoopFigures& loop() const { return *summary.loop; }
  const SummaryTiming& timing() const { return summary.loop->timing; }
};

// The periods of summary.json's timing that the runs must share.
struct TimingKey {
  const char* name;
  double SummaryTiming::*value;
};
constexpr TimingKey kTimingKeys[] = {{"output_period_sec", &SummaryTiming::output_period_sec},
                                     {"input_period_sec", &SummaryTiming::input_period_sec},
                                     {"arm_period_sec", &SummaryTiming::arm_period_sec},
                                     {"measurement_delay_sec", &SummaryTiming::measurement_delay_sec}};

RunInfo ReadRun(const std::string& dir) {
  RunInfo r;
  r.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UserError(dir + " is not a run folder (no such folder)");
  r.abs_dir = fs::absolute(dir).lexically_normal().string();
  if (r.abs_dir.size() > 1 && r.abs_dir.back() == '/') r.abs_dir.pop_back();
  using mrvs::summary::InRun;
  using mrvs::summary::RunFile;
  const std::string summary_path = InRun(dir, RunFile::kSummary), errors_path = InRun(dir, RunFile::kErrors);
  for (const RunFile f : {RunFile::kSummary, RunFile::kErrors})
    if (!fs::is_regular_file(InRun(dir, f), ec))
      throw UserError(dir + " is not a run folder (no " + mrvs::summary::FileName(f) + ")");
  Json summary;
  try {
    summary = mrvs::io::ReadJson(summary_path);
  } catch (const RunError& e) {
    throw UserError(e.what());
  }
  if (!summary.is_object()) throw UserError(summary_path + ": not a JSON object");
  try {
    r.summary = RunSummary::FromJson(summary);
  } catch (const RunError& e) {  // "summary.json: KEY: REASON"
    throw UserError(dir + "/" + e.what());
  }
  if (!r.summary.loop) {
    const std::string& why = r.summary.error;
    throw UserError(summary_path + " has no timing (the run did not finish" + (why.empty() ? "" : ": " + why) + ")");
  }
  for (const TimingKey& k : kTimingKeys)
    if (!std::isfinite(r.timing().*k.value))
      throw UserError(summary_path + ": timing." + k.name + " is missing or not a number");
  mrvs::io::CsvTable errors;
  try {
    errors = mrvs::io::ReadCsv(errors_path);
  } catch (const RunError& e) {
    throw UserError(e.what());
  }
  namespace column = mrvs::summary::column;
  for (const char* c : {column::kTime, column::kErrorX, column::kErrorY})
    if (std::find(errors.columns.begin(), errors.columns.end(), c) == errors.columns.end())
      throw UserError(errors_path + " has no column " + c);
  if (errors.rows.empty()) throw UserError(errors_path + " has no rows");
  const size_t it = errors.Index(column::kTime);
  r.t_first = errors.rows.front()[it];
  r.t_last = errors.rows.back()[it];
  if (!std::isfinite(r.t_first) || !std::isfinite(r.t_last))
    throw UserError(errors_path + ": t_sec is not a number in its first or last row");
  // The duration the run was asked for (a run that stopped early has a shorter errors.csv).
  try {
    const YAML::Node y = YAML::LoadFile(InRun(dir, RunFile::kScenario));
    if (y.IsMap() && y["duration_sec"] && y["duration_sec"].IsScalar()) r.duration_sec = y["duration_sec"].as<double>();
  } catch (const YAML::Exception&) {
    // No scenario.yaml or no readable duration: errors.csv's span is compared alone.
  }
  return r;
}

bool Same(double a, double b, double tol) { return std::fabs(a - b) <= tol; }

// Refuses runs whose time axes differ, naming the first run, the other and the values.
//
// What is compared: Ty, Tu, the arm period, Td (summary.json timing) and the duration (scenario.yaml's
// duration_sec, and errors.csv's time span, which a run that stopped early makes shorter). Tu is part of
// the refusal: the paper's Fig. 9b compares the multirate controller with the single-rate one, and
// config/paper_fig9_single_rate.yaml keeps input_period_sec = 0.01 s like the multirate scenarios (the
// single-rate controller holds its input for the whole Ty, but the arm's command period is still Tu, and
// its summary.json records Tu = 0.01 s with M = 1), so the two figures' runs agree on Tu and a run of
// another Tu is another experiment. T0 is not compared: it is the controller's model of the target, not
// the time axis (the steady-state plot then uses the longest T0).
void CheckSameTiming(const std::vector<RunInfo>& runs) {
  const RunInfo& a = runs.front();
  const SummaryTiming& ta = a.timing();
  for (size_t i = 1; i < runs.size(); ++i) {
    const RunInfo& b = runs[i];
    const SummaryTiming& tb = b.timing();
    auto refuse = [&](const std::string& what, const std::string& va, const std::string& vb) {
      throw UserError(fmt::format("runs differ in timing: {} = {} ({}) vs {} ({})", what, va, a.label, vb, b.label));
    };
    for (const TimingKey& k : kTimingKeys) {
      const double x = ta.*k.value, y = tb.*k.value;
      if (!Same(x, y, 1e-9 * std::max(std::fabs(x), std::fabs(y))))
        refuse(std::string("timing.") + k.name, mrvs::FormatDouble(x), mrvs::FormatDouble(y));
    }
    if (std::isfinite(a.duration_sec) && std::isfinite(b.duration_sec) &&
        !Same(a.duration_sec, b.duration_sec, 1e-9 * std::max(a.duration_sec, b.duration_sec)))
      refuse("duration_sec", mrvs::FormatDouble(a.duration_sec), mrvs::FormatDouble(b.duration_sec));
    const double h = ta.arm_period_sec;
    auto span = [](const RunInfo& r) {
      std::string s = fmt::format("{} to {} s", mrvs::FormatDouble(r.t_first), mrvs::FormatDouble(r.t_last));
      if (!r.summary.complete) s += ", an incomplete run";
      return s;
    };
    if (!Same(a.t_first, b.t_first, 0.5 * h) || !Same(a.t_last, b.t_last, 0.5 * h))
      refuse("errors.csv t_sec", span(a), span(b));
  }
}

void AssignLabels(std::vector<RunInfo>& runs, const Options& o) {
  if (o.has_labels) {
    std::vector<std::string> labels;
    for (size_t begin = 0;;) {
      const size_t comma = o.labels.find(',', begin);
      labels.push_back(o.labels.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    if (labels.size() != runs.size())
      throw UserError(fmt::format("--labels {}: {} label{} for {} runs", o.labels, labels.size(),
                                  labels.size() == 1 ? "" : "s", runs.size()));
    std::set<std::string> seen;
    for (size_t i = 0; i < labels.size(); ++i) {
      const std::string& l = labels[i];
      if (l.empty()) throw UserError(fmt::format("--labels {}: label {} is empty", o.labels, i + 1));
      for (unsigned char c : l)
        if (c < 0x20 || c == 0x7f) throw UserError(fmt::format("--labels: label {} holds a control character", i + 1));
      if (!seen.insert(l).second) throw UserError("--labels " + o.labels + ": '" + l + "' is given twice");
      runs[i].label = l;
    }
    return;
  }
  // Default: the scenario name; the folder's name added where two runs have the same scenario; the
  // run's position added where even that is not unique.
  std::map<std::string, int> count;
  for (auto& r : runs) {
    r.label = r.summary.scenario;
    if (r.label.empty()) r.label = fs::path(r.abs_dir).filename().string();
    ++count[r.label];
  }
  for (auto& r : runs)
    if (count[r.label] > 1) r.label += "@" + fs::path(r.abs_dir).filename().string();
  std::map<std::string, int> again;
  for (const auto& r : runs) ++again[r.label];
  for (size_t i = 0; i < runs.size(); ++i)
    if (again[runs[i].label] > 1) runs[i].label += fmt::format("#{}", i + 1);
}

// A figure of a run's summary, named as in summary.json.
struct Metric {
  std::string name;
  std::function<double(const RunInfo&)> value;  // NaN where the summary has none
  bool count = false;                           // an integer, as summary.json has it
};

// The error figures of a run (null without them); with `of_switch`, only for a run whose controller switched
// (the feedforward one: its summary has the switch's figures only then).
const ErrorMetrics* Errors(const RunInfo& r, bool of_switch) {
  const auto& e = r.loop().errors;
  return e && (!of_switch || e->switch_instant_sec >= 0) ? &*e : nullptr;
}

std::vector<Metric> Metrics(const std::vector<RunInfo>& runs) {
  std::vector<Metric> m;
  auto error = [&](const char* name, double ErrorMetrics::*v, bool of_switch) {
    m.push_back({name, [v, of_switch](const RunInfo& r) {
                   const ErrorMetrics* e = Errors(r, of_switch);
                   return e ? e->*v : std::nan("");
                 }});
  };
  error("steady_rms_m", &ErrorMetrics::steady_rms_m, false);
  error("steady_rms_x_m", &ErrorMetrics::steady_rms_x_m, false);
  error("steady_rms_y_m", &ErrorMetrics::steady_rms_y_m, false);
  error("steady_max_m", &ErrorMetrics::steady_max_m, false);
  error("initial_error_m", &ErrorMetrics::initial_error_m, false);
  error("peak_error_m", &ErrorMetrics::peak_error_m, false);
  error("settle_time_sec", &ErrorMetrics::settle_time_sec, false);
  // The feedforward controller's switch: only when a run has one.
  if (std::any_of(runs.begin(), runs.end(), [](const RunInfo& r) { return Errors(r, true) != nullptr; })) {
    error("switch_instant_sec", &ErrorMetrics::switch_instant_sec, true);
    error("error_at_switch_m", &ErrorMetrics::error_at_switch_m, true);
    error("peak_after_switch_m", &ErrorMetrics::peak_after_switch_m, true);
    error("settle_after_switch_sec", &ErrorMetrics::settle_after_switch_sec, true);
  }
  auto frames = [&](const char* name, int LoopFigures::*v) {
    m.push_back({name, [v](const RunInfo& r) { return static_cast<double>(r.loop().*v); }, true});
  };
  frames("frames_valid", &LoopFigures::frames_valid);
  frames("frames_dropped", &LoopFigures::frames_dropped);
  frames("frames_invalid", &LoopFigures::frames_invalid);
  m.push_back({"feature_error_rms_px", [](const RunInfo& r) { return r.loop().feature_error_rms_px; }});
  m.push_back({"linear_steady_rms_m",
               [](const RunInfo& r) { return r.summary.linear ? r.summary.linear->steady_rms_m : std::nan(""); }});
  m.push_back({"steady_rms_vs_linear", [](const RunInfo& r) { return r.summary.steady_rms_vs_linear(); }});
  m.push_back({"realtime_factor", [](const RunInfo& r) { return r.loop().realtime_factor(); }});
  return m;
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// One cell of the printed table: lengths in mm, counts as integers, the rest with 4 significant digits.
std::string Shown(const std::string& metric, double v) {
  if (!std::isfinite(v)) return "-";
  if (EndsWith(metric, "_m")) return fmt::format("{:.4g}", 1e3 * v);
  if (metric.rfind("frames_", 0) == 0) return fmt::format("{:.0f}", v);
  return fmt::format("{:.4g}", v);
}

std::string ShownName(const std::string& metric) {
  if (EndsWith(metric, "_m")) return metric.substr(0, metric.size() - 2) + " [mm]";
  if (EndsWith(metric, "_sec")) return metric.substr(0, metric.size() - 4) + " [s]";
  if (EndsWith(metric, "_px")) return metric.substr(0, metric.size() - 3) + " [px]";
  return metric;
}

// Display width of UTF-8 text (code points; labels are mostly ASCII).
size_t Width(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string Pad(const std::string& s, size_t width, bool right) {
  const size_t w = Width(s);
  const std::string fill(w < width ? width - w : 0, ' ');
  return right ? fill + s : s + fill;
}

// compare.csv (one row per metric, one column per run) into *csv_out, and compare.json.
mrvs::summary::CompareSummary TablesOf(const std::vector<RunInfo>& runs, const std::vector<Metric>& metrics,
                                       std::string* csv_out) {
  std::string& csv = *csv_out;
  csv = "metric";
  for (const auto& r : runs) csv += "," + mrvs::io::CsvCell(r.label);
  csv += "\n";
  mrvs::summary::CompareSummary c;
  for (const auto& m : metrics) {
    csv += m.name;
    Json per = Json::object();
    for (const auto& r : runs) {
      const double v = m.value(r);
      csv += "," + (std::isfinite(v) ? mrvs::FormatDouble(v) : std::string());
      // As summary.json has it: counts stay integers.
      per[r.label] = !std::isfinite(v) ? Json(nullptr) : m.count ? Json(std::llround(v)) : Json(v);
    }
    csv += "\n";
    c.metrics[m.name] = per;
  }
  double t0_max = 0;
  for (const auto& r : runs) {
    c.runs.push_back(
        {r.label, r.abs_dir, r.summary.scenario, r.loop().controller, r.summary.scenario_hash, r.summary.complete});
    c.name += (c.name.empty() ? "" : " vs ") + r.label;
    const double t0 = r.timing().base_period_sec;
    if (std::isfinite(t0)) t0_max = std::max(t0_max, t0);
  }
  const SummaryTiming& timing = runs.front().timing();
  c.timing = {timing.output_period_sec,          timing.input_period_sec, timing.arm_period_sec,
              timing.measurement_delay_sec,      runs.front().t_first,    runs.front().t_last,
              t0_max > 0 ? t0_max : std::nan("")};
  return c;
}

// The table on the screen (lengths in mm).
void PrintTable(const std::vector<RunInfo>& runs, const std::vector<Metric>& metrics) {
  const SummaryTiming& timing = runs.front().timing();
  fmt::print("mrvs_compare: {} runs, Ty {} s, Tu {} s, arm {} s, Td {} s, t {} to {} s\n", runs.size(),
             mrvs::FormatDouble(timing.output_period_sec), mrvs::FormatDouble(timing.input_period_sec),
             mrvs::FormatDouble(timing.arm_period_sec), mrvs::FormatDouble(timing.measurement_delay_sec),
             mrvs::FormatDouble(runs.front().t_first), mrvs::FormatDouble(runs.front().t_last));
  for (const auto& r : runs) {
    fmt::print("  {}: {} ({}), {}{}\n", r.label, r.summary.scenario, r.loop().controller, r.abs_dir,
               r.summary.complete ? "" : "  [incomplete run]");
  }
  std::vector<std::vector<std::string>> table;
  table.push_back({"metric"});
  for (const auto& r : runs) table.back().push_back(r.label);
  for (const auto& m : metrics) {
    table.push_back({ShownName(m.name)});
    for (const auto& r : runs) table.back().push_back(Shown(m.name, m.value(r)));
  }
  std::vector<size_t> width(runs.size() + 1, 0);
  for (const auto& row : table)
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], Width(row[c]));
  fmt::print("\n");
  for (const auto& row : table) {
    std::string line = " ";
    for (size_t c = 0; c < row.size(); ++c)
      line += " " + Pad(row[c], width[c], c > 0) + (c + 1 < row.size() ? " " : "");
    fmt::print("{}\n", line);
  }
  fmt::print("\n");
}

int Main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& s : args) {
    if (s == "--") break;
    if (s == "--help" || s == "-h") {
      fmt::print("mrvs_compare {} - compares finished run folders of the same timing\n\n{}", mrvs::cli::Version(),
                 mrvs::cli::CommandHelp(Command()));
      return 0;
    }
    if (s == "--version") {
      fmt::print("mrvs_compare {}{}\n", mrvs::cli::Version(),
                 *mrvs::cli::GitDescribe() ? fmt::format(" ({})", mrvs::cli::GitDescribe()) : "");
      return 0;
    }
  }
  const Options o = ParseArgs(args);
  std::vector<RunInfo> runs;
  std::set<std::string> seen;
  for (const auto& d : o.dirs) {
    runs.push_back(ReadRun(d));
    if (!seen.insert(runs.back().abs_dir).second) throw UserError(d + " is given twice");
  }
  AssignLabels(runs, o);
  CheckSameTiming(runs);

  const std::string out = o.out;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw RunError("cannot create the output folder " + out + ": " + (ec ? ec.message() : "not a directory"));
  // What an earlier comparison left: no stale plot passes for this one.
  for (const mrvs::summary::SweepFileSpec& f : mrvs::summary::CompareFiles()) fs::remove(fs::path(out) / f.name, ec);
  for (const std::string& f : mrvs::summary::EarlierCompareFiles()) fs::remove(fs::path(out) / f, ec);

  const std::vector<Metric> metrics = Metrics(runs);
  std::string csv;
  mrvs::summary::CompareSummary compare = TablesOf(runs, metrics, &csv);
  using mrvs::summary::CompareFile;
  using mrvs::summary::InCompare;
  mrvs::io::WriteFileAtomic(InCompare(out, CompareFile::kTable), csv);
  mrvs::io::WriteJson(InCompare(out, CompareFile::kSummary), compare.ToJson());

  std::string plot_note, report_note;
  if (!o.no_plots) {
    try {
      std::vector<mrvs::summary::ComparedRun> compared;
      for (const auto& r : runs)
        compared.push_back(
            {r.label, r.summary,
             mrvs::summary::ReadErrorSamples(mrvs::summary::InRun(r.dir, mrvs::summary::RunFile::kErrors))});
      mrvs::summary::DrawCompareFigures(out, compared, compare.name);
    } catch (const RunError& e) {
      plot_note = e.what();
      compare.plot_error = plot_note;
      mrvs::io::WriteJson(InCompare(out, CompareFile::kSummary), compare.ToJson());
    }
  }
  try {
    mrvs::io::RunPageScript("report.py", {"compare", out});
  } catch (const RunError& e) {
    report_note = e.what();
  }

  PrintTable(runs, metrics);
  if (!plot_note.empty()) fmt::print("  plots: {}\n", plot_note);
  if (!report_note.empty()) fmt::print("  report: {}\n", report_note);
  std::string listed;
  for (const mrvs::summary::SweepFileSpec& f : mrvs::summary::CompareFiles())
    if (fs::exists(fs::path(out) / f.name)) listed += " " + f.name;
  fmt::print("  outputs in {}/:{}\n", fs::absolute(out).lexically_normal().string(), listed);
  std::fflush(stdout);
  // The tables are written; what was asked to show them is not: no success.
  if (!plot_note.empty()) throw RunError("the comparison's figures are not drawn: " + plot_note);
  if (!report_note.empty()) throw RunError("the comparison's page is not written: " + report_note);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return mrvs::cli::RunGuarded("mrvs_compare", [&] { return Main(argc, argv); });
}
