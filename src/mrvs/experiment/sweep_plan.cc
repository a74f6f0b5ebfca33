#include "mrvs/experiment/sweep_plan.h"

#include <cmath>
#include <filesystem>
#include <type_traits>

#include <fmt/core.h>

#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"
#include "mrvs/io/json_fields.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::experiment {

namespace fs = std::filesystem;

namespace {

using StateNames = std::vector<std::pair<const char*, PointState>>;
const StateNames kStateNames = {{"done", PointState::kDone},
                                {"failed", PointState::kFailed},
                                {"interrupted", PointState::kInterrupted},
                                {"pending", PointState::kPending}};

}  // namespace

// sweep.json's and point.json's parts, each key named once for writing and reading (io/json_fields.h).
// In this namespace, not an unnamed one, so that the archives find them by argument-dependent lookup.
// a.Required(key, field): a key every document has; a.Optional(key, field): one that the documents of
// early versions lack (read as the field's default; a std::optional field written only when it has a
// value); a.Inline(marker, part): a part whose keys stand at this level, present when `marker` is.

const StateNames& FieldNames(PointState) { return kStateNames; }

// The metrics in sweep.csv's order, the counts (IsCountMetric) as integers, as summary.json has them; a
// non-finite figure is null.
constexpr auto kVisitMetrics = [](auto& a, std::vector<std::pair<std::string, double>>& m) {
  if constexpr (std::decay_t<decltype(a)>::kReading) {
    m.clear();
    for (const std::string& k : a.Keys()) {
      m.emplace_back(k, 0.0);
      a(k.c_str(), m.back().second);
    }
  } else {
    for (const auto& [k, v] : m) {
      if (IsCountMetric(k) && std::isfinite(v))
        a(k.c_str(), static_cast<int64_t>(std::llround(v)));
      else
        a(k.c_str(), v);
    }
  }
};

template <class A>
void Visit(A& a, PlannedPoint& p) {
  a.Required("index", p.index);
  a.Required("name", p.name);
  a.Required("values", p.values);
  a.Required("overrides", p.overrides);
  a.Required("scenario_hash", p.scenario_hash);
}

template <class A>
void Visit(A& a, PoolRun& r) {
  a.Required("jobs", r.jobs);
  a.Required("points_run", r.points_run);
  a.Required("failed", r.failed);
  a.Required("pool_wall_sec", r.pool_wall_sec);
}

template <class A>
void Visit(A& a, PointResult& r) {
  a.Required("name", r.name);
  a.Required("index", r.index);
  a.Required("status", r.status);
  a.Required("error", r.error);
  a.Required("values", r.values);
  a("metrics", r.metrics, kVisitMetrics);
}

template <class A>
void Visit(A& a, SweepResults& r) {
  a.Required("results", r.results);
  a.Required("done", r.done);
  a.Required("failed", r.failed);
  a.Required("pending", r.pending);
}

template <class A>
void Visit(A& a, SweepPlan& p) {
  a.Required("sweep_file", p.sweep_file);
  a.Required("base", p.base);
  a.Required("mrvs_version", p.mrvs_version);
  a.Required("git_describe", p.git_describe);
  a.Optional("lcm_url", p.lcm_url);
  a.Required("swept_keys", p.swept_keys);
  a.Optional("zip_keys", p.zip_keys);
  a.Required("metrics", p.metrics);
  a.Required("analysis", p.analysis);
  a.Required("points", p.points);
  a.Optional("last_run", p.last_run);
  a.Inline("results", p.collected);
}

template <class A>
void Visit(A& a, PointStatus& s) {
  a.Required("name", s.name);
  a.Required("index", s.index);
  a.Required("status", s.status);
  a.Required("exit_status", s.exit_status);
  a.Required("error", s.error);
  a.Required("wall_sec", s.wall_sec);
  a.Required("host", s.host);
}

namespace {

// A document read from `path`: a parse error or an unsound value names the file (io::ReadJson names it).
template <class T>
T ReadDocument(const std::string& path) {
  return io::FieldReader::Document<T>(io::ReadJson(path), path);
}

}  // namespace

const char* PointStateName(PointState s) {
  for (const auto& [name, state] : kStateNames)
    if (state == s) return name;
  MRVS_CHECK(false, "PointStateName: not a PointState");
  return "";
}

std::string ValueOf(const PointValues& values, const std::string& key) {
  for (const auto& [k, v] : values)
    if (k == key) return v;
  return "";
}

SweepPlan SweepPlan::Of(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& lcm_url) {
  SweepPlan p;
  p.sweep_file = fs::absolute(spec.file).lexically_normal().string();
  p.base = fs::absolute(spec.base).lexically_normal().string();
  p.mrvs_version = cli::Version();
  p.git_describe = cli::GitDescribe();
  p.lcm_url = lcm_url;
  p.swept_keys = SweptKeys(spec);
  for (const auto& k : spec.zip) p.zip_keys.push_back(k.key);
  p.metrics = MetricNames(spec);
  p.analysis = spec.analysis;
  for (const SweepPoint& sp : points)
    p.points.push_back({sp.index, sp.name, sp.values, sp.overrides, sp.scenario.resolved_hash});
  return p;
}

io::Json SweepPlan::ToJson() const { return io::FieldWriter::Document(*this); }

SweepPlan SweepPlan::FromJson(const io::Json& j, const std::string& where) {
  return io::FieldReader::Document<SweepPlan>(j, where);
}

SweepPlan SweepPlan::Read(const std::string& path) { return ReadDocument<SweepPlan>(path); }

void SweepPlan::Write(const std::string& path) const { io::WriteJson(path, ToJson()); }

io::Json PointStatus::ToJson() const { return io::FieldWriter::Document(*this); }

PointStatus PointStatus::FromJson(const io::Json& j, const std::string& where) {
  return io::FieldReader::Document<PointStatus>(j, where);
}

PointStatus PointStatus::Read(const std::string& path) { return ReadDocument<PointStatus>(path); }

void PointStatus::Write(const std::string& path) const { io::WriteJson(path, ToJson()); }

std::optional<PointStatus> ReadPointStatus(const std::string& point_dir) {
  const std::string path = summary::InPoint(point_dir, summary::PointFile::kStatus);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  try {
    return PointStatus::Read(path);
  } catch (const RunError&) {
    return std::nullopt;
  }
}

std::string WhyNotDone(const SweepPlan& plan, const std::string& dir, size_t i) {
  SweepPoint p;
  p.dir = summary::PointDir(dir, plan.points[i].name);
  p.scenario.resolved_hash = plan.points[i].scenario_hash;
  return WhyNotDone(p);
}

bool PointIsDone(const SweepPlan& plan, const std::string& dir, size_t i) { return WhyNotDone(plan, dir, i).empty(); }

void WritePlan(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& dir,
               const std::string& lcm_url) {
  const std::string points_dir = summary::InSweep(dir, summary::SweepFile::kPoints);
  const std::string plan_path = summary::InSweep(dir, summary::SweepFile::kPlan);
  std::error_code ec;
  fs::create_directories(points_dir, ec);
  if (ec) throw RunError("cannot create " + points_dir + ": " + ec.message());
  if (fs::exists(plan_path)) {  // the same folder for another sweep would mix their points
    std::string planned;
    try {  // only the sweep file: a plan unsound otherwise is planned again
      planned = io::Get<std::string>(io::ReadJson(plan_path), "sweep_file", plan_path);
    } catch (const RunError&) {
    }
    if (!planned.empty() && planned != fs::absolute(spec.file).lexically_normal().string())
      throw UserError(dir + " holds the sweep " + planned + ", not " + spec.file + "; give another --out");
  }
  for (const auto& p : points) {
    fs::create_directories(p.dir, ec);
    if (ec) throw RunError("cannot create " + p.dir + ": " + ec.message());
    std::string values;
    for (const auto& [k, v] : p.values) values += "#   " + k + " = " + v + "\n";
    io::WriteFileAtomic(summary::InPoint(p.dir, summary::PointFile::kScenario),
                        scenario::ResolvedYaml(p.scenario, p.dir,
                                               "# Point " + p.name + " of the sweep " + spec.file + " (base " +
                                                   spec.base + "):\n" + values));
  }
  SweepPlan::Of(spec, points, lcm_url).Write(plan_path);
}

}  // namespace mrvs::experiment
