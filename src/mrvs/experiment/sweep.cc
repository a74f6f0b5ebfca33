#include "mrvs/experiment/sweep.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include "mrvs/common/error.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/controller.h"
#include "mrvs/control/design.h"
#include "mrvs/io/csv.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::experiment {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxValues = 10000;  // one swept key's list

std::string Flow(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

[[noreturn]] void Fail(const std::string& file, const std::string& message) { throw UserError(file + ": " + message); }

// A map of swept keys: each key a scenario key path, each value a non-empty list.
std::vector<SweptKey> ReadSwept(const std::string& file, const YAML::Node& node, const std::string& section) {
  std::vector<SweptKey> out;
  if (!node || node.IsNull()) return out;
  if (!node.IsMap()) Fail(file, section + " must be a map of scenario keys to lists of values");
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const std::string path = section + "." + key;
    if (key.empty() || key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos)
      Fail(file, path + " is not a key path such as camera.noise_stddev");
    if (!kv.second.IsSequence())
      Fail(file, path + " = " + ShortText(NodeText(kv.second)) + " must be a list of values");
    if (kv.second.size() == 0) Fail(file, path + " must list at least one value");
    if (kv.second.size() > kMaxValues)
      Fail(file, fmt::format("{} must list at most {} values (it lists {})", path, kMaxValues, kv.second.size()));
    SweptKey k{key, {}};
    for (const auto& v : kv.second) {
      if (v.IsNull()) Fail(file, path + " must not list an empty value");
      k.values.push_back(Flow(v));
    }
    out.push_back(std::move(k));
  }
  return out;
}

std::string PadIndex(int i, size_t total) {
  const size_t width = std::max<size_t>(3, fmt::formatted_size("{}", total > 0 ? total - 1 : 0));
  return fmt::format("{:0{}}", i, width);
}

const std::vector<std::string>& BaseMetrics() {
  static const std::vector<std::string> names = {
      "steady_rms_m",         "steady_max_m",         "settle_time_sec",
      "error_at_switch_m",    "peak_after_switch_m",  "settle_after_switch_sec",
      "frames_done",          "frames_valid",         "frames_invalid",
      "frames_dropped",       "feature_error_rms_px", "linear_steady_rms_m",
      "steady_rms_vs_linear", "realtime_factor",      "wall_sec"};
  return names;
}

}  // namespace

SweepSpec LoadSweep(const std::string& file) {
  const YAML::Node root = LoadYamlFile(file);
  if (!root.IsMap()) Fail(file, "a sweep file must be a map with base, set, grid, zip, repeats, analysis");
  SweepSpec spec;
  spec.file = file;
  static const std::set<std::string> known = {"base", "set", "grid", "zip", "repeats", "analysis"};
  for (const auto& kv : root)
    if (!known.count(kv.first.Scalar()))
      Fail(file, ShortText(kv.first.Scalar()) + " is not a known key (known: analysis, base, grid, repeats, set, zip)");
  const YAML::Node base = root["base"];
  if (!base || base.IsNull()) Fail(file, "base is required (missing): the scenario file the points start from");
  if (!base.IsScalar() || base.Scalar().empty()) Fail(file, "base must be the path of a scenario file");
  const fs::path b(base.Scalar());
  spec.base = b.is_absolute() ? b.string() : (fs::path(file).parent_path() / b).lexically_normal().string();
  if (!fs::is_regular_file(spec.base)) Fail(file, "base = " + ShortText(base.Scalar()) + ": no such file " + spec.base);

  std::set<std::string> swept;
  auto claim = [&](const std::string& section, const std::string& key) {
    if (!swept.insert(key).second) Fail(file, section + "." + key + " is set or swept twice");
  };
  if (const YAML::Node set = root["set"]; set && !set.IsNull()) {
    if (!set.IsMap()) Fail(file, "set must be a map of scenario keys to values");
    for (const auto& kv : set) {
      claim("set", kv.first.Scalar());
      spec.sets.push_back(kv.first.Scalar() + "=" + Flow(kv.second));
    }
  }
  spec.grid = ReadSwept(file, root["grid"], "grid");
  spec.zip = ReadSwept(file, root["zip"], "zip");
  for (const auto& k : spec.grid) claim("grid", k.key);
  for (const auto& k : spec.zip) claim("zip", k.key);
  for (const auto& k : spec.zip)
    if (k.values.size() != spec.zip.front().values.size())
      Fail(file, fmt::format("zip.{} lists {} values, zip.{} lists {}: zip lists go together", k.key, k.values.size(),
                             spec.zip.front().key, spec.zip.front().values.size()));
  if (const YAML::Node rep = root["repeats"]; rep && !rep.IsNull()) {
    if (!rep.IsMap()) Fail(file, "repeats must be a map with seeds: [list] or count: N");
    for (const auto& kv : rep)
      if (kv.first.Scalar() != "seeds" && kv.first.Scalar() != "count")
        Fail(file, "repeats." + ShortText(kv.first.Scalar()) + " is not a known key (known: count, seeds)");
    if (rep["seeds"] && rep["count"]) Fail(file, "repeats takes seeds or count, not both");
    claim("repeats", kSeedKey);
    if (const YAML::Node seeds = rep["seeds"]) {
      if (!seeds.IsSequence() || seeds.size() == 0) Fail(file, "repeats.seeds must be a non-empty list of seeds");
      for (const auto& s : seeds) {
        int v = -1;
        try {
          v = s.as<int>();
        } catch (const YAML::Exception&) {
        }
        if (v < 0) Fail(file, "repeats.seeds = " + ShortText(NodeText(seeds)) + " must hold non-negative integers");
        if (std::find(spec.seeds.begin(), spec.seeds.end(), v) != spec.seeds.end())
          Fail(file, fmt::format("repeats.seeds must not repeat a seed ({})", v));
        spec.seeds.push_back(v);
      }
    } else if (const YAML::Node count = rep["count"]) {
      int n = 0;
      try {
        n = count.as<int>();
      } catch (const YAML::Exception&) {
      }
      if (n < 1 || static_cast<size_t>(n) > kMaxValues)
        Fail(file, fmt::format("repeats.count = {} must lie in [1, {}]", ShortText(NodeText(count)), kMaxValues));
      for (int i = 1; i <= n; ++i) spec.seeds.push_back(i);
    }
  }
  if (const YAML::Node an = root["analysis"]; an && !an.IsNull()) {
    const std::string known = fmt::format("(known: {}, {})", kErrorRatioAnalysis, kFig10Analysis);
    if (!an.IsSequence()) Fail(file, "analysis must be a list " + known);
    for (const auto& a : an) {
      const std::string name = a.IsScalar() ? a.Scalar() : NodeText(a);
      if (name != kErrorRatioAnalysis && name != kFig10Analysis)
        Fail(file, "analysis = " + ShortText(NodeText(an)) + ": unknown analysis " + ShortText(name) + " " + known);
      if (!HasAnalysis(spec, name)) spec.analysis.push_back(name);
    }
    if (HasAnalysis(spec, kFig10Analysis)) {
      if (!HasAnalysis(spec, kErrorRatioAnalysis)) spec.analysis.insert(spec.analysis.begin(), kErrorRatioAnalysis);
      if (!swept.count(kOrderKey) || !swept.count(kControllerTypeKey))
        Fail(file, fmt::format("analysis {} needs {} and {} among the swept keys", kFig10Analysis, kOrderKey,
                               kControllerTypeKey));
    }
  }
  // The number of points, bounded before any is made.
  double n = 1;
  for (const auto& k : spec.grid) n *= static_cast<double>(k.values.size());
  if (!spec.zip.empty()) n *= static_cast<double>(spec.zip.front().values.size());
  if (!spec.seeds.empty()) n *= static_cast<double>(spec.seeds.size());
  if (n > static_cast<double>(kMaxPoints))
    Fail(file, fmt::format("the sweep has {} points, more than the limit of {}",
                           n < 1e15 ? fmt::format("{}", static_cast<long long>(n)) : "over 1e15", kMaxPoints));
  return spec;
}

bool HasAnalysis(const SweepSpec& spec, const std::string& name) {
  return std::find(spec.analysis.begin(), spec.analysis.end(), name) != spec.analysis.end();
}

std::vector<std::string> SweptKeys(const SweepSpec& spec) {
  std::vector<std::string> keys;
  for (const auto& k : spec.grid) keys.push_back(k.key);
  for (const auto& k : spec.zip) keys.push_back(k.key);
  if (!spec.seeds.empty()) keys.push_back(kSeedKey);
  return keys;
}

std::vector<SweepPoint> PlanSweep(const SweepSpec& spec, const std::string& out_dir) {
  // Every combination: grid keys (the first slowest), then the zip index, then the seed.
  std::vector<std::vector<std::pair<std::string, std::string>>> combos = {{}};
  auto expand = [&](const std::vector<std::vector<std::pair<std::string, std::string>>>& choices) {
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& c : combos)
      for (const auto& choice : choices) {
        auto v = c;
        v.insert(v.end(), choice.begin(), choice.end());
        next.push_back(std::move(v));
      }
    combos = std::move(next);
  };
  for (const auto& k : spec.grid) {
    std::vector<std::vector<std::pair<std::string, std::string>>> choices;
    for (const auto& v : k.values) choices.push_back({{k.key, v}});
    expand(choices);
  }
  if (!spec.zip.empty()) {
    std::vector<std::vector<std::pair<std::string, std::string>>> choices(spec.zip.front().values.size());
    for (const auto& k : spec.zip)
      for (size_t i = 0; i < k.values.size(); ++i) choices[i].push_back({k.key, k.values[i]});
    expand(choices);
  }
  if (!spec.seeds.empty()) {
    std::vector<std::vector<std::pair<std::string, std::string>>> choices;
    for (int s : spec.seeds) choices.push_back({{kSeedKey, std::to_string(s)}});
    expand(choices);
  }
  std::vector<SweepPoint> points;
  // Sweeps run many points: videos and plots are off unless the sweep file's set turns them on, and the
  // points' pages are written by collect, all in one process (a Python start per point costs more than a
  // short run's loop).
  const std::vector<std::string> defaults = {"output.video=false", "output.plots=false", "output.report=false"};
  for (size_t i = 0; i < combos.size(); ++i) {
    SweepPoint p;
    p.index = static_cast<int>(i);
    p.values = combos[i];
    p.overrides = defaults;
    p.overrides.insert(p.overrides.end(), spec.sets.begin(), spec.sets.end());
    std::string what;
    for (const auto& [k, v] : p.values) {
      p.overrides.push_back(k + "=" + v);
      what += (what.empty() ? "" : "\n") + k + "=" + v;
    }
    p.name = "p" + PadIndex(p.index, combos.size()) + "-" + scenario::HashText(what).substr(0, 8);
    p.dir = (fs::path(out_dir) / summary::FileName(summary::SweepFile::kPoints) / p.name).string();
    std::vector<std::string> sets = p.overrides;
    sets.push_back("output.dir=" + p.dir);
    try {
      p.scenario = scenario::LoadScenario(spec.base, sets);
      p.scenario.file = spec.base;
      // The design is part of a point's validity, as for mrvs_run.
      control::DesignController(p.scenario.plant, p.scenario.timing, p.scenario.controller);
    } catch (const UserError& e) {
      std::string values;
      for (const auto& [k, v] : p.values) values += (values.empty() ? "" : ", ") + k + "=" + v;
      throw UserError(spec.file + ": point " + p.name + (values.empty() ? "" : " (" + values + ")") + ": " + e.what());
    }
    points.push_back(std::move(p));
  }
  return points;
}

std::vector<std::string> MetricNames(const SweepSpec& spec) {
  std::vector<std::string> names = BaseMetrics();
  if (HasAnalysis(spec, kErrorRatioAnalysis)) {
    names.push_back("error_ratio_pipeline");
    names.push_back("error_ratio_analysis");
    names.push_back("error_ratio_floor");
  }
  return names;
}

bool IsDeterministicMetric(const std::string& name) { return name != "realtime_factor" && name != "wall_sec"; }

bool IsCountMetric(const std::string& name) { return name.rfind("frames_", 0) == 0; }

double RunErrorRatio(const std::string& errors_csv, const std::array<double, 2>& center_m, double t0, double t1) {
  const io::CsvTable t = io::ReadCsv(errors_csv);
  namespace column = summary::column;
  const auto& time = t.Column(column::kTime);
  const auto& ex = t.Column(column::kErrorX);
  const auto& ey = t.Column(column::kErrorY);
  const auto& px = t.Column(column::kTargetX);
  const auto& py = t.Column(column::kTargetY);
  if (time.empty() || time.back() < t1 - 1e-9)
    throw RunError(fmt::format("{}: the run ends at {} s, before the end of the E_R window {:f} s", errors_csv,
                               time.empty() ? "0" : fmt::format("{:f}", time.back()), t1));
  double ee = 0, xx = 0;
  for (size_t i = 1; i < time.size(); ++i) {
    if (time[i - 1] < t0 - 1e-9 || time[i] > t1 + 1e-9) continue;
    const double dt = time[i] - time[i - 1];
    auto e2 = [&](size_t j) { return ex[j] * ex[j] + ey[j] * ey[j]; };
    auto x2 = [&](size_t j) {
      const double dx = px[j] - center_m[0], dy = py[j] - center_m[1];
      return dx * dx + dy * dy;
    };
    ee += 0.5 * dt * (e2(i - 1) + e2(i));
    xx += 0.5 * dt * (x2(i - 1) + x2(i));
  }
  if (!(xx > 0)) throw RunError(errors_csv + ": the target does not move in the E_R window");
  return std::sqrt(ee / xx);
}

PointMetrics CollectPoint(const SweepSpec& spec, const SweepPoint& point, const summary::RunSummary& sum) {
  PointMetrics m;
  // NaN for a part the summary has none of: the frame loop's figures (a run that never reached it), the
  // errors (no sample), the switch (a controller without one), the exact linear counterpart.
  const double none = std::nan("");
  const summary::LoopFigures* loop = sum.loop ? &*sum.loop : nullptr;
  const summary::ErrorMetrics* e = loop && loop->errors ? &*loop->errors : nullptr;
  const bool switched = e && e->switch_instant_sec >= 0;
  auto put = [&](const std::string& k, double v) { m.values.emplace_back(k, v); };
  put("steady_rms_m", e ? e->steady_rms_m : none);
  put("steady_max_m", e ? e->steady_max_m : none);
  put("settle_time_sec", e ? e->settle_time_sec : none);
  put("error_at_switch_m", switched ? e->error_at_switch_m : none);
  put("peak_after_switch_m", switched ? e->peak_after_switch_m : none);
  put("settle_after_switch_sec", switched ? e->settle_after_switch_sec : none);
  put("frames_done", sum.frames_done);
  put("frames_valid", loop ? loop->frames_valid : none);
  put("frames_invalid", loop ? loop->frames_invalid : none);
  put("frames_dropped", loop ? loop->frames_dropped : none);
  put("feature_error_rms_px", loop ? loop->feature_error_rms_px : none);
  put("linear_steady_rms_m", sum.linear ? sum.linear->steady_rms_m : none);
  put("steady_rms_vs_linear", sum.steady_rms_vs_linear());  // NaN without the linear counterpart
  put("realtime_factor", loop ? loop->realtime_factor() : none);
  put("wall_sec", sum.run_wall_sec.value_or(none));
  if (HasAnalysis(spec, kErrorRatioAnalysis)) {
    const scenario::Scenario& s = point.scenario;
    if (s.target.type != scenario::TargetType::kSine)
      throw UserError(spec.file + ": analysis " + kErrorRatioAnalysis +
                      " needs a sine target (target.type: sine); point " + point.name + " has another");
    const int k = s.target.order;
    const double T0 = s.target.period_sec, t_s = s.analysis.settle_time_sec;
    double pipeline = std::nan("");
    try {
      pipeline =
          RunErrorRatio(summary::InRun(point.dir, summary::RunFile::kErrors), s.target.center_m, t_s, t_s + k * T0);
    } catch (const RunError&) {
    }
    // The exact linear model of the same controller (eq (28), as mrvs_analyze error-ratio computes it).
    auto ctrl = control::MakeController(control::DesignController(s.plant, s.timing, s.controller));
    const double analysis = control::ErrorRatio(s.plant, ctrl.get(), k * 2.0 * M_PI / T0, t_s, k * T0);
    put("error_ratio_pipeline", pipeline);
    put("error_ratio_analysis", analysis);
    // What the feature error alone leaves: its RMS in metres on the target plane (pinhole, eq. (27):
    // px * depth / focal) over the sine's RMS |A| / sqrt(2).
    const double amplitude = std::hypot(s.target.amplitude_m[0], s.target.amplitude_m[1]);
    put("error_ratio_floor", (loop ? loop->feature_error_rms_px : none) * s.camera.depth_m / s.camera.focal_px /
                                 (amplitude / std::sqrt(2.0)));
  }
  return m;
}

std::string WhyNotDone(const SweepPoint& point) {
  const std::string path = summary::InRun(point.dir, summary::RunFile::kSummary);
  const std::string name = summary::FileName(summary::RunFile::kSummary);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "no " + name;
  summary::RunSummary s;
  try {
    s = summary::RunSummary::Read(path);
  } catch (const RunError& e) {  // unreadable, too large, or a value of the wrong kind
    return e.what();
  }
  if (!s.complete) return "its run is not complete" + (s.error.empty() ? "" : ": " + s.error);
  if (s.scenario_hash != point.scenario.resolved_hash)
    return name + " is of another scenario (hash " + s.scenario_hash + ", planned " + point.scenario.resolved_hash +
           ")";
  if (!s.exit_status) return name + " has no exit status of its processes: its mrvs_run did not end";
  // Every file the summary lists is still there (a run that crossed another's in this folder may have
  // removed some).
  for (const std::string& f : s.files.value_or(std::vector<std::string>{}))
    if (!fs::exists(fs::path(point.dir) / f, ec)) return f + ", which " + name + " lists, is missing";
  return "";
}

bool PointIsDone(const SweepPoint& point) { return WhyNotDone(point).empty(); }

}  // namespace mrvs::experiment
