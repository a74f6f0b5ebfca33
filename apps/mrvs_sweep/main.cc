// mrvs_sweep: parameter sweeps (docs/SWEEP.md).
//   mrvs_sweep run FILE --out DIR [--jobs N] [--force] [--lcm-url URL]
//              [--backend local|slurm] [--partition P] [--max-parallel K] [--time MIN]
//   mrvs_sweep run-point DIR INDEX [--force]   one point (what each Slurm array task runs)
//              [--camera-run-id ID]           ... with the camera worker told to serve run ID
//   mrvs_sweep collect DIR                      sweep.csv, sweep.json, plots, sweep.html
//   mrvs_sweep status DIR                       done / running / failed, with squeue for a Slurm sweep
// Every point is resolved and validated before anything runs (a bad point: exit 2, naming it). Points run
// as full mrvs_run commands, each with its own run id, so that any number share one LCM URL. Locally, each
// slot of the pool keeps one camera process up for all its points (mrvs_camera worker; --camera-per-point:
// a camera process per point, as each Slurm task has).
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/launcher.h"
#include "mrvs/common/process.h"
#include "mrvs/experiment/sweep.h"
#include "mrvs/experiment/sweep_figures.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/page_script.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using mrvs::RunError;
using mrvs::UserError;
using mrvs::io::Json;

// The subcommands' arguments, options and help, each from one definition (common/cli.h).
using mrvs::cli::CommandSpec;

CommandSpec RunCommand() {
  CommandSpec c;
  c.app = "mrvs_sweep";
  c.name = "run";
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
             {"backend", "local|slurm", "where the points run (default: local)", false, true},
             {"partition", "P", "the Slurm partition (--backend slurm)", false, true},
             {"max-parallel", "K", "at most K tasks of the job array at once (--backend slurm)", false, true},
             {"time", "MIN", "each task's time limit in minutes (--backend slurm)", false, true}};
  return c;
}

CommandSpec RunPointCommand() {
  CommandSpec c;
  c.app = "mrvs_sweep";
  c.name = "run-point";
  c.summary = "Runs point INDEX of a planned sweep DIR (each Slurm array task runs this).";
  c.positionals = {{"DIR", "the sweep's folder (planned by run)"}, {"INDEX", "the point, from 0"}};
  c.flags = {{"force", "", "run it even if it is done"},
             {"camera-run-id", "ID", "the run id that the slot's camera worker serves (the local pool)", false, true}};
  return c;
}

CommandSpec CollectCommand() {
  CommandSpec c;
  c.app = "mrvs_sweep";
  c.name = "collect";
  c.summary =
      "Writes DIR/sweep.csv (one row per point: swept keys, then metrics), DIR/sweep.json, the plots (each\n"
      "metric against each numeric swept key) and DIR/sweep.html.";
  c.positionals = {{"DIR", "the sweep's folder"}};
  return c;
}

CommandSpec StatusCommand() {
  CommandSpec c;
  c.app = "mrvs_sweep";
  c.name = "status";
  c.summary = "Counts the points done, failed, running and pending (and asks squeue for a Slurm sweep).";
  c.positionals = {{"DIR", "the sweep's folder"}};
  return c;
}

const std::vector<CommandSpec>& Commands() {
  static const std::vector<CommandSpec> all = {RunCommand(), RunPointCommand(), CollectCommand(), StatusCommand()};
  return all;
}

// mrvs_sweep --help: every subcommand's line and what it does; `mrvs_sweep SUBCOMMAND --help` has its options.
std::string Usage() {
  std::string text;
  for (size_t i = 0; i < Commands().size(); ++i)
    text += mrvs::cli::Wrapped(std::string(i == 0 ? "usage: " : "       ") + mrvs::cli::CommandLine(Commands()[i]),
                               7 + Commands()[i].app.size() + 1 + Commands()[i].name.size() + 1);
  for (const CommandSpec& c : Commands()) text += "\n" + c.name + ":\n" + c.summary + "\n";
  text += "\n'mrvs_sweep SUBCOMMAND --help' describes its arguments and options.\n";
  text += "\nexit codes: 0 success, 2 bad usage or a bad sweep file or point, 1 a point failed or a run error\n";
  return text;
}

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

void OnSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

void InstallSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int StopSignal() { return g_signal.load(); }

std::string SelfDir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RunError("cannot find the mrvs binaries (/proc/self/exe)");
  return p.parent_path().string();
}

int PositiveInt(const std::string& flag, const std::string& text, int max) {
  size_t pos = 0;
  long v = -1;
  try {
    v = std::stol(text, &pos);
  } catch (const std::exception&) {
  }
  if (pos != text.size() || v < 1 || v > max)
    throw UserError(fmt::format("--{} {}: expected an integer in [1, {}]", flag, text, max));
  return static_cast<int>(v);
}

std::string Duration(double sec) {
  if (!std::isfinite(sec) || sec < 0) return "--:--";
  const long s = std::lround(sec);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  return fmt::format("{:02}:{:02}", s / 60, s % 60);
}

// ---- the plan: DIR/sweep.json and DIR/points/NAME/point.yaml ------------------------------------------

struct PlanPoint {
  std::string name;
  std::string scenario_hash;
  std::map<std::string, std::string> values;  // swept key -> its value at this point
};

// sweep.json, as written, and what the subcommands read of it (checked once, in ReadPlan).
struct Plan {
  std::string dir;
  Json json;
  std::string sweep_file, lcm_url;
  std::vector<std::string> swept_keys, analysis;
  std::vector<PlanPoint> points;
  size_t size() const { return points.size(); }
  std::string PointDir(size_t i) const { return dir + "/points/" + points[i].name; }
};

Plan ReadPlan(const std::string& dir) {
  const std::string path = dir + "/sweep.json";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UserError(dir + ": no such sweep folder");
  if (!fs::is_regular_file(path, ec))
    throw UserError(dir + ": not a sweep folder (no sweep.json; make one with mrvs_sweep run)");
  Plan p;
  p.dir = dir;
  try {
    using mrvs::io::Get;
    p.json = mrvs::io::ReadJson(path);
    p.sweep_file = Get<std::string>(p.json, "sweep_file", path);
    p.lcm_url = p.json.contains("lcm_url") ? Get<std::string>(p.json, "lcm_url", path) : "";
    p.swept_keys = Get<std::vector<std::string>>(p.json, "swept_keys", path);
    p.analysis = Get<std::vector<std::string>>(p.json, "analysis", path);
    const auto points = Get<Json::array_t>(p.json, "points", path);
    for (size_t i = 0; i < points.size(); ++i) {
      const std::string where = fmt::format("{}: points[{}]", path, i);
      p.points.push_back({Get<std::string>(points[i], "name", where),
                          Get<std::string>(points[i], "scenario_hash", where),
                          Get<std::map<std::string, std::string>>(points[i], "values", where)});
    }
  } catch (const RunError& e) {
    throw UserError(std::string(e.what()) + " (not a sweep plan written by mrvs_sweep run)");
  }
  return p;
}

Json PlanJson(const mrvs::experiment::SweepSpec& spec, const std::vector<mrvs::experiment::SweepPoint>& points,
              const std::string& lcm_url) {
  Json keys = Json::array(), metrics = Json::array(), analysis = Json::array(), ps = Json::array();
  for (const auto& k : mrvs::experiment::SweptKeys(spec)) keys.push_back(k);
  Json zip_keys = Json::array();
  for (const auto& k : spec.zip) zip_keys.push_back(k.key);
  for (const auto& m : mrvs::experiment::MetricNames(spec)) metrics.push_back(m);
  for (const auto& a : spec.analysis) analysis.push_back(a);
  for (const auto& p : points) {
    Json values = Json::object(), overrides = Json::array();
    for (const auto& [k, v] : p.values) values[k] = v;
    for (const auto& o : p.overrides) overrides.push_back(o);
    ps.push_back(Json{{"index", p.index},
                      {"name", p.name},
                      {"values", values},
                      {"overrides", overrides},
                      {"scenario_hash", p.scenario.resolved_hash}});
  }
  return Json{{"sweep_file", fs::absolute(spec.file).lexically_normal().string()},
              {"base", fs::absolute(spec.base).lexically_normal().string()},
              {"mrvs_version", mrvs::cli::Version()},
              {"git_describe", mrvs::cli::GitDescribe()},
              {"lcm_url", lcm_url},
              {"swept_keys", keys},
              {"zip_keys", zip_keys},
              {"metrics", metrics},
              {"analysis", analysis},
              {"points", ps}};
}

// A point's status file, point.json: written by run-point when the point ends.
Json PointStatus(const std::string& point_dir) {
  try {
    return mrvs::io::ReadJson(point_dir + "/point.json");
  } catch (const RunError&) {
    return Json();
  }
}

// A member of a point's point.json or of a row of sweep.json: "" or NaN where `j` has none of that type.
std::string Text(const Json& j, const std::string& key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : "";
}

double Number(const Json& j, const std::string& key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

bool Done(const Plan& plan, size_t i) {
  mrvs::experiment::SweepPoint p;
  p.dir = plan.PointDir(i);
  p.scenario.resolved_hash = plan.points[i].scenario_hash;
  return mrvs::experiment::PointIsDone(p);
}

// ---- run-point ---------------------------------------------------------------------------------------

int RunPoint(const std::vector<std::string>& argv) {
  const mrvs::cli::CommandArgs a = mrvs::cli::ParseCommand(RunPointCommand(), argv);
  const Plan plan = ReadPlan(a.positional[0]);
  size_t pos = 0;
  long index = -1;
  try {
    index = std::stol(a.positional[1], &pos);
  } catch (const std::exception&) {
  }
  if (pos != a.positional[1].size() || index < 0 || static_cast<size_t>(index) >= plan.size())
    throw UserError(
        fmt::format("run-point: INDEX {} is not a point of {} (0 to {})", a.positional[1], plan.dir, plan.size() - 1));
  const size_t i = static_cast<size_t>(index);
  const std::string name = plan.points[i].name;
  const std::string dir = plan.PointDir(i);
  if (!a.switches.count("force") && Done(plan, i)) {
    fmt::print("mrvs_sweep: {} already done\n", name);
    return 0;
  }
  InstallSignals();
  // Everything the run prints goes to its folder's run.log.
  const std::string log = dir + "/run.log";
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError("cannot create " + log + ": " + std::strerror(errno));
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(fd, STDOUT_FILENO);
  ::dup2(fd, STDERR_FILENO);
  ::close(fd);
  std::vector<std::string> run = {SelfDir() + "/mrvs_run", "--config", dir + "/point.yaml", "--out", dir};
  if (a.values.count("camera-run-id")) {  // the pool's camera worker of this slot serves it
    run.insert(run.end(), {"--camera", "attached", "--run-id", a.Value("camera-run-id")});
  }
  if (!plan.lcm_url.empty()) {
    run.push_back("--lcm-url");
    run.push_back(plan.lcm_url);
  }
  char host[256] = "";
  ::gethostname(host, sizeof(host) - 1);
  const auto t0 = Clock::now();
  mrvs::RunLauncher launcher(/*with_loop_socket=*/false);
  mrvs::ChildProcess& c = launcher.Start("mrvs_run", run);
  launcher.Wait(mrvs::grace::kRunCommandSec, g_stop, &StopSignal);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const bool ok = c.ok() && Done(plan, i);
  std::string error;
  if (!ok) error = g_stop.load() ? "interrupted" : c.last_line.empty() ? "mrvs_run " + c.HowEnded() : c.last_line;
  mrvs::io::WriteJson(dir + "/point.json", Json{{"name", name},
                                                {"index", static_cast<int>(i)},
                                                {"status", ok              ? "done"
                                                           : g_stop.load() ? "interrupted"
                                                                           : "failed"},
                                                {"exit_status", c.status()},
                                                {"error", error},
                                                {"wall_sec", wall},
                                                {"host", host}});
  return ok ? 0 : 1;
}

// ---- collect -----------------------------------------------------------------------------------------

std::string Cell(double v) { return std::isfinite(v) ? mrvs::FormatDouble(v) : ""; }

// DIR/fig10_pipeline.csv from the done points' rows: E_R(k) of the pipeline beside the exact linear model,
// per controller type; the same points, for the figure.
std::vector<mrvs::experiment::Fig10Point> WriteFig10(const std::string& dir, const Json& rows) {
  std::map<int, std::map<std::string, std::pair<double, double>>> by_k;  // k -> type -> (analysis, pipeline)
  for (size_t i = 0; i < rows.size(); ++i) {
    const Json& r = rows[i];
    if (Text(r, "status") != "done") continue;
    const int k = std::atoi(Text(r.at("values"), "target.order").c_str());
    const std::string type = Text(r.at("values"), "controller.type");
    by_k[k][type] = {Number(r.at("metrics"), "error_ratio_analysis"), Number(r.at("metrics"), "error_ratio_pipeline")};
  }
  std::vector<mrvs::experiment::Fig10Point> points;
  mrvs::io::CsvWriter f(dir + "/fig10_pipeline.csv", {"k", "analysis_multirate", "pipeline_multirate",
                                                      "analysis_single_rate", "pipeline_single_rate"});
  for (const auto& [k, by_type] : by_k) {
    const auto& types = by_type;  // a lambda captures no structured binding (C++17)
    auto get = [&types](const std::string& t) {
      auto it = types.find(t);
      return it == types.end() ? std::make_pair(std::nan(""), std::nan("")) : it->second;
    };
    const auto mr = get("multirate_feedback_repetitive"), sr = get("single_rate");
    f.Row({static_cast<double>(k), mr.first, mr.second, sr.first, sr.second});
    points.push_back({static_cast<double>(k), mr.first, mr.second, sr.first, sr.second});
  }
  f.Close();
  return points;
}

int Collect(const std::string& dir, bool quiet) {
  const Plan plan = ReadPlan(dir);
  mrvs::experiment::SweepSpec spec;
  spec.file = plan.sweep_file;
  spec.analysis = plan.analysis;
  const std::vector<std::string>& keys = plan.swept_keys;
  // This version's metrics, also for a folder planned before.
  const std::vector<std::string> metrics = mrvs::experiment::MetricNames(spec);
  std::vector<std::string> columns = {"point", "status"};
  columns.insert(columns.end(), keys.begin(), keys.end());
  columns.insert(columns.end(), metrics.begin(), metrics.end());
  columns.push_back("error");
  mrvs::io::CsvWriter csv(dir + "/sweep.csv", columns);
  Json rows = Json::array();
  int done = 0, failed = 0, pending = 0;
  std::vector<std::string> failures;
  mrvs::experiment::SweepFigureInput figures;  // the finished points, for the figures
  figures.swept_keys = keys;
  figures.metrics = metrics;
  if (plan.json.contains("zip_keys") && plan.json["zip_keys"].is_array())
    for (const auto& k : plan.json["zip_keys"])
      if (k.is_string()) figures.zip_keys.push_back(k.get<std::string>());
  for (size_t i = 0; i < plan.size(); ++i) {
    const PlanPoint& pp = plan.points[i];
    const std::string pdir = plan.PointDir(i);
    const bool ok = Done(plan, i);
    const Json st = PointStatus(pdir);
    std::string status = ok ? "done" : st.contains("status") ? Text(st, "status") : "pending";
    if (status == "done" && !ok) status = "failed";  // its summary is gone or of another scenario
    std::string error = ok ? "" : Text(st, "error");
    std::vector<std::string> cells = {pp.name, status};
    Json values = Json::object();
    for (const auto& k : keys) {
      const auto it = pp.values.find(k);
      const std::string v = it == pp.values.end() ? "" : it->second;
      cells.push_back(v);
      values[k] = v;
    }
    Json mj = Json::object();
    if (ok) {
      ++done;
      mrvs::experiment::SweepPoint p;
      p.index = static_cast<int>(i);
      p.name = pp.name;
      p.dir = pdir;
      try {
        p.scenario = mrvs::scenario::LoadScenario(pdir + "/point.yaml");
        const auto m = mrvs::experiment::CollectPoint(
            spec, p, mrvs::summary::RunSummary::Read(mrvs::summary::InRun(pdir, mrvs::summary::RunFile::kSummary)));
        std::map<std::string, double> byname(m.values.begin(), m.values.end());
        mrvs::experiment::SweepFigureRow fr;
        for (const auto& k : keys) fr.values[k] = Text(values, k);
        fr.metrics = byname;
        figures.rows.push_back(std::move(fr));
        for (const auto& name : metrics) {
          const double v = byname.count(name) ? byname[name] : std::nan("");
          cells.push_back(Cell(v));
          // Counts as integers, as summary.json has them.
          mj[name] = name.rfind("frames_", 0) == 0 && std::isfinite(v) ? Json(std::llround(v)) : Json(v);
        }
      } catch (const std::exception& e) {
        error = std::string("cannot collect: ") + e.what();
        for (size_t k = cells.size(); k < 2 + keys.size() + metrics.size(); ++k) cells.push_back("");
      }
    } else {
      (status == "pending" || status == "running" ? pending : failed) += 1;
      if (status != "pending") failures.push_back(pp.name + ": " + (error.empty() ? status : error));
      for (size_t k = 0; k < metrics.size(); ++k) cells.push_back("");
    }
    cells.resize(2 + keys.size() + metrics.size());
    cells.push_back(error);
    csv.TextRow(cells);
    rows.push_back(Json{{"name", pp.name},
                        {"index", static_cast<int>(i)},
                        {"status", status},
                        {"error", error},
                        {"values", values},
                        {"metrics", mj}});
  }
  csv.Close();
  // fig10: E_R(k) through the pipeline beside the exact linear model, per controller type.
  const bool fig10 = std::find(spec.analysis.begin(), spec.analysis.end(), "fig10") != spec.analysis.end();
  const std::vector<mrvs::experiment::Fig10Point> fig10_points =
      fig10 ? WriteFig10(dir, rows) : std::vector<mrvs::experiment::Fig10Point>{};
  Json out = plan.json;
  Json metric_list = Json::array();
  for (const auto& m : metrics) metric_list.push_back(m);
  out["metrics"] = metric_list;
  out["results"] = rows;
  out["done"] = done;
  out["failed"] = failed;
  out["pending"] = pending;
  mrvs::io::WriteJson(dir + "/sweep.json", out);
  std::string plot_error;
  try {  // the figures, drawn here (milliseconds: no plotting process)
    mrvs::experiment::DrawSweepFigures(dir, figures, fig10_points);
  } catch (const RunError& e) {
    plot_error = e.what();
  }
  try {  // the pages, sweep.html and each point's report.html (report.py: Python's standard library only)
    mrvs::io::RunPageScript("report.py", {"sweep", dir});
  } catch (const RunError& e) {
    plot_error += (plot_error.empty() ? "" : "; ") + std::string(e.what());
  }
  if (!quiet) {
    fmt::print("mrvs_sweep: {}: {} points: {} done, {} failed, {} pending\n", dir, plan.size(), done, failed, pending);
    fmt::print("  wrote {}/sweep.csv, sweep.json{}{}\n", dir, fig10 ? ", fig10_pipeline.csv" : "",
               plot_error.empty() ? ", plots and sweep.html" : "");
  }
  if (!plot_error.empty()) fmt::print("  plots: {}\n", plot_error);
  for (const auto& f : failures) fmt::print("  failed: {}\n", f);
  return failed > 0 ? 1 : 0;
}

// ---- run ---------------------------------------------------------------------------------------------

std::string FindOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "";
  for (size_t begin = 0; begin <= p.size();) {
    const size_t colon = std::min(p.find(':', begin), p.size());
    const std::string d = p.substr(begin, colon - begin);
    if (!d.empty()) {
      const std::string f = d + "/" + program;
      if (::access(f.c_str(), X_OK) == 0) return f;
    }
    begin = colon + 1;
  }
  return "";
}

// A value for a bash script, single-quoted.
std::string BashQuoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int SubmitSlurm(const Plan& plan, const mrvs::cli::CommandArgs& a, bool force) {
  const std::string sbatch = FindOnPath("sbatch");
  if (sbatch.empty()) throw UserError("--backend slurm needs sbatch on the PATH (Debian package slurm-client)");
  const int max_parallel =
      a.values.count("max-parallel") ? PositiveInt("max-parallel", a.Value("max-parallel"), 100000) : 0;
  const int minutes = a.values.count("time") ? PositiveInt("time", a.Value("time"), 525600) : 0;
  const std::string sdir = plan.dir + "/slurm";
  fs::create_directories(sdir);
  const std::string dir = fs::absolute(plan.dir).lexically_normal().string();
  std::string script = "#!/bin/bash\n";
  script += "# One array task per point of the sweep in " + dir + " (written by mrvs_sweep run --backend slurm).\n";
  script += "#SBATCH --job-name=mrvs_sweep\n";
  script +=
      fmt::format("#SBATCH --array=0-{}{}\n", plan.size() - 1, max_parallel ? fmt::format("%{}", max_parallel) : "");
  script += "#SBATCH --output=" + dir + "/slurm/task_%a.out\n";
  script += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  if (a.values.count("partition")) script += "#SBATCH --partition=" + a.Value("partition") + "\n";
  if (minutes) script += fmt::format("#SBATCH --time={}\n", minutes);
  script += "exec " + BashQuoted(SelfDir() + "/mrvs_sweep") + " run-point " + BashQuoted(dir) +
            " \"$SLURM_ARRAY_TASK_ID\"" + (force ? " --force" : "") + "\n";
  mrvs::io::WriteFileAtomic(sdir + "/array.sbatch", script);
  std::string out;
  const mrvs::ChildProcess r = mrvs::RunCaptured("sbatch", {sbatch, "--parsable", sdir + "/array.sbatch"}, &out);
  if (!r.ok()) throw RunError("sbatch " + r.HowEnded() + (r.last_line.empty() ? "" : ": " + r.last_line));
  std::string job = out.substr(0, out.find_first_of(";\n"));
  if (job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
    throw RunError("sbatch printed no job id: " + out);
  mrvs::io::WriteFileAtomic(sdir + "/job_id", job + "\n");
  fmt::print("mrvs_sweep: submitted {} points as Slurm job {} ({}/array.sbatch)\n", plan.size(), job, sdir);
  fmt::print("  follow it: mrvs_sweep status {0}; then: mrvs_sweep collect {0}\n", plan.dir);
  std::fflush(stdout);
  return 0;
}

// Every point's folder with its point.yaml (the resolved scenario, its swept values in the header), and
// sweep.json, the plan that run-point, collect and status read. A folder planned for another sweep is
// refused.
void WritePlan(const mrvs::experiment::SweepSpec& spec, const std::vector<mrvs::experiment::SweepPoint>& points,
               const std::string& dir, const std::string& url) {
  std::error_code ec;
  fs::create_directories(dir + "/points", ec);
  if (ec) throw RunError("cannot create " + dir + "/points: " + ec.message());
  if (fs::exists(dir + "/sweep.json")) {  // the same folder for another sweep would mix their points
    try {
      const Json old = mrvs::io::ReadJson(dir + "/sweep.json");
      const std::string planned = Text(old, "sweep_file");
      if (!planned.empty() && planned != fs::absolute(spec.file).lexically_normal().string())
        throw UserError(dir + " holds the sweep " + planned + ", not " + spec.file + "; give another --out");
    } catch (const RunError&) {
    }
  }
  for (const auto& p : points) {
    fs::create_directories(p.dir, ec);
    if (ec) throw RunError("cannot create " + p.dir + ": " + ec.message());
    std::string values;
    for (const auto& [k, v] : p.values) values += "#   " + k + " = " + v + "\n";
    mrvs::io::WriteFileAtomic(p.dir + "/point.yaml",
                              mrvs::scenario::ResolvedYaml(p.scenario, p.dir,
                                                           "# Point " + p.name + " of the sweep " + spec.file +
                                                               " (base " + spec.base + "):\n" + values));
  }
  mrvs::io::WriteJson(dir + "/sweep.json", PlanJson(spec, points, url));
}

// The local pool's camera workers: one per slot, up for all of the slot's points. Each point's run is told
// its run id (mrvs_run --camera attached --run-id), the worker is told the same id with the point's
// scenario and folder on its standard input. A worker that ends is started again for the slot's next point
// (the point it served fails by its controller's timeout).
class CameraWorkers {
 public:
  CameraWorkers(mrvs::Supervisor& procs, std::string dir, std::string url, int slots)
      : procs_(procs),
        dir_(std::move(dir)),
        url_(std::move(url)),
        workers_(static_cast<size_t>(slots), nullptr),
        starts_(static_cast<size_t>(slots), 0) {
    std::error_code ec;  // the workers' logs of this run of the pool (an earlier run's go)
    fs::remove_all(dir_ + "/camera_workers", ec);
    fs::create_directories(dir_ + "/camera_workers", ec);
  }

  /// Tells the slot's worker (started now if it has none, or replaced if it has ended) to serve `run_id`.
  void Serve(int slot, const std::string& run_id, const std::string& point_dir) {
    const std::string request = "serve\t" + run_id + "\t" + point_dir + "/point.yaml\t" + point_dir + "\n";
    if (procs_.WriteStdin(WorkerFor(slot), request)) return;
    // Its pipe is closed: it has ended, or is ending, unreaped yet. Replaced now.
    mrvs::ChildProcess*& w = workers_[static_cast<size_t>(slot)];
    fmt::print(stderr, "mrvs_sweep: the camera worker of slot {} takes no request ({}); starting another\n", slot,
               w->HowEnded());
    std::fflush(stderr);
    procs_.Signal(*w, SIGKILL);
    w = nullptr;
    if (!procs_.WriteStdin(WorkerFor(slot), request))
      throw RunError(fmt::format("the camera worker of slot {} takes no request", slot));
  }

  void Signal(int sig) {
    for (mrvs::ChildProcess* w : workers_)
      if (w) procs_.Signal(*w, sig);
  }

  /// The workers read end of file and exit; one that does not within a second is stopped.
  void End() {
    for (mrvs::ChildProcess* w : workers_)
      if (w) procs_.CloseStdin(*w);
    for (int k = 0; k < 50 && std::any_of(workers_.begin(), workers_.end(), [](auto* w) { return w && !w->done; }); ++k)
      procs_.Poll(20);
    Signal(SIGTERM);
  }

 private:
  mrvs::ChildProcess& WorkerFor(int slot) {
    mrvs::ChildProcess*& w = workers_[static_cast<size_t>(slot)];
    if (w && !w->done) return *w;
    if (w) {
      fmt::print(stderr, "mrvs_sweep: the camera worker of slot {} {}{}; starting another\n", slot, w->HowEnded(),
                 w->last_line.empty() ? "" : ": " + w->last_line);
      std::fflush(stderr);
    }
    std::vector<std::string> cmd = {SelfDir() + "/mrvs_camera", "worker"};
    if (!url_.empty()) cmd.insert(cmd.end(), {"--lcm-url", url_});
    // Its log: slotK.log, then slotK-2.log for the slot's second worker, ... (each keeps what it served).
    const int n = ++starts_[static_cast<size_t>(slot)];
    w = &procs_.Start(fmt::format("camera worker {}", slot), cmd,
                      n == 1 ? fmt::format("{}/camera_workers/slot{}.log", dir_, slot)
                             : fmt::format("{}/camera_workers/slot{}-{}.log", dir_, slot, n),
                      /*forward_stderr=*/false, /*stdin_pipe=*/true);
    return *w;
  }

  mrvs::Supervisor& procs_;
  std::string dir_, url_;
  std::vector<mrvs::ChildProcess*> workers_;
  std::vector<int> starts_;
};

// The points of a planned sweep run locally, `jobs` at once, each a run-point child.
class LocalPool {
 public:
  LocalPool(const Plan& plan, int jobs, bool force, bool warm, std::string url)
      : plan_(plan), jobs_(jobs), force_(force), url_(std::move(url)), tty_(::isatty(STDOUT_FILENO)) {
    for (size_t i = 0; i < plan.size(); ++i)
      if (force || !Done(plan, i)) todo_.push_back(i);
    skipped_ = plan.size() - todo_.size();
    slot_busy_.assign(static_cast<size_t>(jobs), false);
    if (warm) workers_.emplace(procs_, plan.dir, url_, jobs);
  }

  /// Runs every point to do; returns the pool's exit code (130 when stopped), collect included.
  int Run();

 private:
  struct Running {
    mrvs::ChildProcess* point;
    size_t index;
    int slot;
  };
  void StartNext();
  void Reap();
  void Progress(bool final) const;

  const Plan& plan_;
  const int jobs_;
  const bool force_;
  const std::string url_;
  const bool tty_;
  std::vector<size_t> todo_;
  size_t skipped_ = 0, next_ = 0, finished_ = 0, failed_ = 0;
  std::vector<std::string> failures_;
  std::vector<Running> running_;
  std::vector<bool> slot_busy_;
  Clock::time_point t0_ = Clock::now();
  mrvs::Supervisor procs_;
  std::optional<CameraWorkers> workers_;  // declared after procs_: goes first
};

void LocalPool::Progress(bool final) const {
  if (!tty_) return;
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
  const double eta = finished_ > 0 ? elapsed / finished_ * (todo_.size() - finished_) : std::nan("");
  fmt::print("\r\033[Kmrvs_sweep: {}/{} done, {} failed, {} running, {} elapsed, ETA {}", finished_ + skipped_,
             plan_.size(), failed_, running_.size(), Duration(elapsed), Duration(eta));
  if (final) fmt::print("\n");
  std::fflush(stdout);
}

void LocalPool::StartNext() {
  const size_t i = todo_[next_++];
  const int slot = static_cast<int>(std::find(slot_busy_.begin(), slot_busy_.end(), false) - slot_busy_.begin());
  std::vector<std::string> cmd = {SelfDir() + "/mrvs_sweep", "run-point", plan_.dir, std::to_string(i)};
  if (force_) cmd.push_back("--force");
  if (workers_) {
    const std::string run_id = mrvs::messaging::NewRunId();
    workers_->Serve(slot, run_id, plan_.PointDir(i));
    cmd.insert(cmd.end(), {"--camera-run-id", run_id});
  }
  slot_busy_[static_cast<size_t>(slot)] = true;
  running_.push_back({&procs_.Start(plan_.points[i].name, cmd, "", /*forward_stderr=*/false), i, slot});
}

// Each point that has ended: counted (an interrupted one is not: it runs again next time), reported.
void LocalPool::Reap() {
  for (auto it = running_.begin(); it != running_.end();) {
    mrvs::ChildProcess* c = it->point;
    if (!c->done) {
      ++it;
      continue;
    }
    const size_t i = it->index;
    slot_busy_[static_cast<size_t>(it->slot)] = false;
    const std::string name = plan_.points[i].name;
    const Json st = PointStatus(plan_.PointDir(i));
    if (Text(st, "status") != "interrupted") {
      ++finished_;
      std::string error;
      if (!c->ok()) {
        ++failed_;
        error = st.contains("error") ? Text(st, "error") : c->last_line;
        if (error.empty()) error = "run-point " + c->HowEnded();
        failures_.push_back(name + ": " + error + " (" + plan_.PointDir(i) + "/run.log)");
      }
      if (!tty_) {
        const double wall = st.contains("wall_sec") ? Number(st, "wall_sec") : 0.0;
        fmt::print("mrvs_sweep: [{}/{}] {} {} in {:.1f} s{}\n", finished_ + skipped_, plan_.size(), name,
                   c->ok() ? "done" : "FAILED", wall, error.empty() ? "" : ": " + error);
        std::fflush(stdout);
      }
    }
    it = running_.erase(it);
  }
}

int LocalPool::Run() {
  fmt::print("mrvs_sweep: {} points in {}, {} at once{}\n", plan_.size(), plan_.dir, jobs_,
             skipped_ ? fmt::format(", {} already done (--force reruns them)", skipped_) : "");
  std::fflush(stdout);
  t0_ = Clock::now();
  while ((next_ < todo_.size() && !g_stop.load()) || !running_.empty()) {
    while (!g_stop.load() && next_ < todo_.size() && running_.size() < static_cast<size_t>(jobs_)) StartNext();
    Progress(false);
    procs_.Poll(200);
    if (g_stop.load()) {
      for (auto& r : running_) procs_.Signal(*r.point, SIGINT);
      if (workers_) workers_->Signal(SIGINT);
    }
    Reap();
  }
  Progress(true);
  if (workers_) workers_->End();
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
  if (g_stop.load()) {
    fmt::print("mrvs_sweep: stopped ({}) after {}: {} of {} points done; run the same command to go on\n",
               g_signal.load() == SIGTERM ? "SIGTERM" : "SIGINT", Duration(elapsed), finished_ + skipped_ - failed_,
               plan_.size());
    std::fflush(stdout);
    Collect(plan_.dir, /*quiet=*/true);
    return 130;
  }
  fmt::print("mrvs_sweep: {} points run in {} ({} failed)\n", todo_.size(), Duration(elapsed), failed_);
  std::fflush(stdout);
  // The pool's own time (without the plan and collect), for bench/sweep.sh.
  Json planned = plan_.json;
  planned["last_run"] = {{"jobs", jobs_},
                         {"points_run", static_cast<long>(todo_.size())},
                         {"failed", static_cast<long>(failed_)},
                         {"pool_wall_sec", elapsed}};
  mrvs::io::WriteJson(plan_.dir + "/sweep.json", planned);
  const int rc = Collect(plan_.dir, false);
  return failed_ > 0 || rc != 0 ? 1 : 0;
}

int RunSweep(const std::vector<std::string>& argv) {
  const mrvs::cli::CommandArgs a = mrvs::cli::ParseCommand(RunCommand(), argv);
  const std::string backend = a.Value("backend", "local");
  if (backend != "local" && backend != "slurm") throw UserError("--backend " + backend + ": must be local or slurm");
  for (const char* f : {"partition", "max-parallel", "time"})
    if (backend == "local" && a.values.count(f)) throw UserError(std::string("--") + f + " is for --backend slurm");
  if (backend == "slurm" && a.values.count("jobs"))
    throw UserError("--jobs is for --backend local (Slurm: --max-parallel)");
  if (backend == "slurm" && a.switches.count("camera-per-point"))
    throw UserError("--camera-per-point is for --backend local (each Slurm task starts its own camera)");
  const long cores = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  const int jobs = a.values.count("jobs") ? PositiveInt("jobs", a.Value("jobs"), 1024) : static_cast<int>(cores);
  const bool force = a.switches.count("force") > 0;
  const std::string dir = a.Value("out");
  const std::string url = a.Value("lcm-url");

  const auto spec = mrvs::experiment::LoadSweep(a.positional[0]);
  const auto points = mrvs::experiment::PlanSweep(spec, dir);  // every point valid, or exit 2 now
  if (backend == "slurm" && FindOnPath("sbatch").empty())
    throw UserError("--backend slurm needs sbatch on the PATH (Debian package slurm-client)");
  WritePlan(spec, points, dir, url);
  const Plan plan = ReadPlan(dir);
  if (backend == "slurm") return SubmitSlurm(plan, a, force);

  InstallSignals();
  // When the points at once fill the cores, the renderer's own threads (llvmpipe rasterises on one per
  // core by default) only add hand-overs between threads: each camera renders in its own thread. The images
  // are the same on any number of threads (llvmpipe rasterises each tile alike), and a user's own
  // LP_NUM_THREADS is kept.
  if (jobs >= cores && std::getenv("LP_NUM_THREADS") == nullptr) ::setenv("LP_NUM_THREADS", "0", 1);
  // Folders whose names a request line cannot carry (a tab or a newline) get a camera per point.
  const bool warm = !a.switches.count("camera-per-point") && dir.find_first_of("\t\n") == std::string::npos;
  return LocalPool(plan, jobs, force, warm, url).Run();
}

// ---- status ------------------------------------------------------------------------------------------

int Status(const std::string& dir) {
  const Plan plan = ReadPlan(dir);
  int done = 0, failed = 0, interrupted = 0, pending = 0;
  std::vector<std::string> failures;
  for (size_t i = 0; i < plan.size(); ++i) {
    if (Done(plan, i)) {
      ++done;
      continue;
    }
    const Json st = PointStatus(plan.PointDir(i));
    const std::string s = Text(st, "status");
    if (s == "failed" || s == "done") {
      ++failed;
      failures.push_back(plan.points[i].name + ": " + (st.contains("error") ? Text(st, "error") : s));
    } else if (s == "interrupted") {
      ++interrupted;
    } else {
      ++pending;
    }
  }
  fmt::print("mrvs_sweep: {}: {} points: {} done, {} failed, {} interrupted, {} not done\n", dir, plan.size(), done,
             failed, interrupted, pending);
  const std::string job_file = dir + "/slurm/job_id";
  if (fs::exists(job_file)) {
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
    } else {
      std::string out;
      const mrvs::ChildProcess r = mrvs::RunCaptured("squeue", {squeue, "-h", "-r", "-j", job, "-o", "%T"}, &out);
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
  }
  for (const auto& f : failures) fmt::print("  failed: {}\n", f);
  std::fflush(stdout);
  return failed > 0 ? 1 : 0;
}

int Main(int argc, char** argv) {
  mrvs::PreferHugePagesInChildren();  // for the camera workers and the runs (each run's mrvs_run too)
  mrvs::PrefaultLibrariesInChildren();
  std::vector<std::string> args(argv + 1, argv + argc);
  const CommandSpec* command = nullptr;
  for (const CommandSpec& c : Commands())
    if (!args.empty() && args[0] == c.name) command = &c;
  for (const auto& s : args) {
    if (s == "--") break;
    if (s == "--help" || s == "-h") {
      fmt::print("mrvs_sweep {} - parameter sweeps of mrvs runs\n\n{}", mrvs::cli::Version(),
                 command ? mrvs::cli::CommandHelp(*command) : Usage());
      return 0;
    }
    if (s == "--version") {
      fmt::print("mrvs_sweep {}\n", mrvs::cli::Version());
      return 0;
    }
  }
  if (args.empty()) throw UserError("a subcommand is required (one of: run, run-point, collect, status); see --help");
  if (!command) throw UserError("unknown subcommand '" + args[0] + "'; see --help");
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (command->name == "run") return RunSweep(rest);
  if (command->name == "run-point") return RunPoint(rest);
  const std::string dir = mrvs::cli::ParseCommand(*command, rest).positional[0];
  return command->name == "collect" ? Collect(dir, false) : Status(dir);
}

}  // namespace

int main(int argc, char** argv) {
  return mrvs::cli::RunGuarded("mrvs_sweep", [&] { return Main(argc, argv); });
}
