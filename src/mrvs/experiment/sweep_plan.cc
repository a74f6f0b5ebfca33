#include "mrvs/experiment/sweep_plan.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <type_traits>

#include <fmt/core.h>

#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::experiment {

namespace fs = std::filesystem;

namespace {

constexpr std::array<std::pair<PointState, const char*>, 4> kStateNames = {{{PointState::kDone, "done"},
                                                                            {PointState::kFailed, "failed"},
                                                                            {PointState::kInterrupted, "interrupted"},
                                                                            {PointState::kPending, "pending"}}};

// One list of each document's keys for writing and for reading: each part's Visit names its keys in order,
// and an archive either writes the fields (Writer) or reads them (Reader), as summary/run_summary.cc does.
// a(key, field) is a key every document has; a.Optional(key, field) one that the documents of early
// versions lack (read as the field's default; a std::optional field: written only when it has a value);
// a.Inline(marker, part) a part whose keys stand at this level, present when `marker` is.

template <class A>
void Visit(A& a, PlannedPoint& p) {
  a("index", p.index);
  a("name", p.name);
  a("values", p.values);
  a("overrides", p.overrides);
  a("scenario_hash", p.scenario_hash);
}

template <class A>
void Visit(A& a, PoolRun& r) {
  a("jobs", r.jobs);
  a("points_run", r.points_run);
  a("failed", r.failed);
  a("pool_wall_sec", r.pool_wall_sec);
}

template <class A>
void Visit(A& a, PointResult& r) {
  a("name", r.name);
  a("index", r.index);
  a("status", r.status);
  a("error", r.error);
  a("values", r.values);
  a("metrics", r.metrics);
}

template <class A>
void Visit(A& a, SweepResults& r) {
  a("results", r.results);
  a("done", r.done);
  a("failed", r.failed);
  a("pending", r.pending);
}

template <class A>
void Visit(A& a, SweepPlan& p) {
  a("sweep_file", p.sweep_file);
  a("base", p.base);
  a("mrvs_version", p.mrvs_version);
  a("git_describe", p.git_describe);
  a.Optional("lcm_url", p.lcm_url);
  a("swept_keys", p.swept_keys);
  a.Optional("zip_keys", p.zip_keys);
  a("metrics", p.metrics);
  a("analysis", p.analysis);
  a("points", p.points);
  a.Optional("last_run", p.last_run);
  a.Inline("results", p.collected);
}

template <class A>
void Visit(A& a, PointStatus& s) {
  a("name", s.name);
  a("index", s.index);
  a("status", s.status);
  a("exit_status", s.exit_status);
  a("error", s.error);
  a("wall_sec", s.wall_sec);
  a("host", s.host);
}

using Metrics = std::vector<std::pair<std::string, double>>;

// Writes each visited field into a JSON object, in the order visited.
class Writer {
 public:
  static constexpr bool kReading = false;
  explicit Writer(io::Json* j) : j_(j) {}
  template <class T>
  void operator()(const char* k, const T& v) {
    (*j_)[k] = Value(v);
  }
  template <class T>
  void Optional(const char* k, const T& v) {
    (*j_)[k] = Value(v);
  }
  template <class T>
  void Optional(const char* k, const std::optional<T>& v) {
    if (v) (*j_)[k] = Value(*v);
  }
  template <class T>
  void Inline(const char* /*marker*/, const std::optional<T>& v) {
    if (v) Visit(*this, const_cast<T&>(*v));
  }

  template <class T>
  static io::Json Value(const T& v) {
    if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
      return io::Json(v);
    } else {
      io::Json j = io::Json::object();
      Writer w(&j);
      Visit(w, const_cast<T&>(v));
      return j;
    }
  }
  static io::Json Value(PointState s) { return PointStateName(s); }
  static io::Json Value(const PointValues& values) {
    io::Json j = io::Json::object();
    for (const auto& [k, v] : values) j[k] = v;
    return j;
  }
  // Counts as integers, as summary.json has them; a non-finite figure is null (io/json.h).
  static io::Json Value(const Metrics& metrics) {
    io::Json j = io::Json::object();
    for (const auto& [k, v] : metrics)
      j[k] = IsCountMetric(k) && std::isfinite(v) ? io::Json(std::llround(v)) : io::Json(v);
    return j;
  }
  template <class T>
  static io::Json Value(const std::vector<T>& list) {
    io::Json j = io::Json::array();
    for (const T& v : list) j.push_back(Value(v));
    return j;
  }

 private:
  io::Json* j_;
};

// Reads each visited field from a JSON object: a key that is missing (but for Optional ones) or holds a
// value of the wrong kind is a RunError "WHERE: PATH: WHY", PATH its place in the document
// ("points[3].values.seed").
class Reader {
 public:
  static constexpr bool kReading = true;
  Reader(const io::Json& j, std::string where, std::string path)
      : j_(j), where_(std::move(where)), path_(std::move(path)) {
    if (!j_.is_object()) Fail(path_.empty() ? "the document" : path_, "not an object");
  }
  template <class T>
  void operator()(const char* k, T& v) const {
    const auto it = j_.find(k);
    if (it == j_.end()) Fail(Path(k), "missing");
    Get(*it, Path(k), v);
  }
  template <class T>
  void Optional(const char* k, T& v) const {
    const auto it = j_.find(k);
    if (it != j_.end()) Get(*it, Path(k), v);
  }
  template <class T>
  void Inline(const char* marker, std::optional<T>& v) const {
    if (j_.contains(marker)) Visit(*this, v.emplace());
  }

 private:
  [[noreturn]] void Fail(const std::string& path, const std::string& why) const {
    throw RunError(where_ + ": " + path + ": " + why);
  }
  std::string Path(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }

  // null reads as NaN: JSON has no NaN, and the writer writes a non-finite number as null.
  void Get(const io::Json& x, const std::string& path, double& v) const {
    if (x.is_null())
      v = std::nan("");
    else if (x.is_number())
      v = x.get<double>();
    else
      Fail(path, "not a number");
  }
  template <class Int, std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>, int> = 0>
  void Get(const io::Json& x, const std::string& path, Int& v) const {
    if (x.is_number_integer())
      v = x.get<Int>();
    else if (x.is_number_float() && x.get<double>() == std::floor(x.get<double>()))
      v = static_cast<Int>(x.get<double>());
    else
      Fail(path, "not a whole number");
  }
  void Get(const io::Json& x, const std::string& path, std::string& v) const {
    if (!x.is_string()) Fail(path, "not a string");
    v = x.get<std::string>();
  }
  void Get(const io::Json& x, const std::string& path, PointState& v) const {
    std::string name;
    Get(x, path, name);
    for (const auto& [state, n] : kStateNames)
      if (name == n) {
        v = state;
        return;
      }
    Fail(path, "'" + name + "' is not one of done, failed, interrupted, pending");
  }
  template <class T>
  void Get(const io::Json& x, const std::string& path, std::vector<std::pair<std::string, T>>& v) const {
    if (!x.is_object()) Fail(path, "not an object");
    v.clear();
    for (const auto& [name, value] : x.items()) {
      v.emplace_back(name, T{});
      Get(value, path + "." + name, v.back().second);
    }
  }
  template <class T>
  void Get(const io::Json& x, const std::string& path, std::vector<T>& v) const {
    if (!x.is_array()) Fail(path, "not a list");
    v.assign(x.size(), T{});
    for (size_t i = 0; i < x.size(); ++i) Get(x[i], fmt::format("{}[{}]", path, i), v[i]);
  }
  template <class T>
  void Get(const io::Json& x, const std::string& path, std::optional<T>& v) const {
    Get(x, path, v.emplace());
  }
  template <class T, class = decltype(Visit(std::declval<Reader&>(), std::declval<T&>()))>
  void Get(const io::Json& x, const std::string& path, T& v) const {
    const Reader r(x, where_, path);
    Visit(r, v);
  }

  const io::Json& j_;
  std::string where_, path_;
};

template <class T>
T FromDocument(const io::Json& j, const std::string& where) {
  T v;
  const Reader r(j, where, "");
  Visit(r, v);
  return v;
}

template <class T>
io::Json ToDocument(const T& v) {
  io::Json j = io::Json::object();
  Writer w(&j);
  Visit(w, const_cast<T&>(v));
  return j;
}

// A document read from `path`: a parse error or an unsound value names the file (io::ReadJson names it).
template <class T>
T ReadDocument(const std::string& path) {
  return FromDocument<T>(io::ReadJson(path), path);
}

}  // namespace

const char* PointStateName(PointState s) {
  for (const auto& [state, name] : kStateNames)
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

io::Json SweepPlan::ToJson() const { return ToDocument(*this); }

SweepPlan SweepPlan::FromJson(const io::Json& j, const std::string& where) { return FromDocument<SweepPlan>(j, where); }

SweepPlan SweepPlan::Read(const std::string& path) { return ReadDocument<SweepPlan>(path); }

void SweepPlan::Write(const std::string& path) const { io::WriteJson(path, ToJson()); }

io::Json PointStatus::ToJson() const { return ToDocument(*this); }

PointStatus PointStatus::FromJson(const io::Json& j, const std::string& where) {
  return FromDocument<PointStatus>(j, where);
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

bool PointIsDone(const SweepPlan& plan, const std::string& dir, size_t i) {
  SweepPoint p;
  p.dir = summary::PointDir(dir, plan.points[i].name);
  p.scenario.resolved_hash = plan.points[i].scenario_hash;
  return PointIsDone(p);
}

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
