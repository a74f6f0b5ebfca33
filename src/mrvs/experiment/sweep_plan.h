#pragma once
// The documents of a sweep folder (docs/SWEEP.md), as typed fields: sweep.json (SweepPlan: the plan that
// `run` writes, the pool's last run, and what `collect` gathered) and each point's point.json
// (PointStatus: how its run-point ended). Each part names its keys once, in one Visit (sweep_plan.cc) for
// writing the document and for reading it back, as summary.json's RunSummary does. Reading is strict: a
// key that is missing or holds a value of another kind is a RunError "FILE: KEY: WHY" naming the file and
// the key's path in it ("out/noise/sweep.json: points[3].scenario_hash: missing"). The files' names are
// those of summary/sweep_folder.h.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mrvs/experiment/sweep.h"
#include "mrvs/io/json.h"

namespace mrvs::experiment {

/// Where a point stands: in point.json (done, failed, interrupted, as its run-point ended) and in the
/// collected results (pending: not run yet).
enum class PointState { kDone, kFailed, kInterrupted, kPending };
/// Its name in point.json, sweep.json and sweep.csv ("done").
const char* PointStateName(PointState s);

/// A swept key -> its value (YAML flow text) at a point, in the plan's order of the keys.
using PointValues = std::vector<std::pair<std::string, std::string>>;
/// The value of `key` in `values`, "" when it has none.
std::string ValueOf(const PointValues& values, const std::string& key);

/// A point of the plan (sweep.json "points").
struct PlannedPoint {
  int index = 0;
  std::string name;  // its folder under points/
  PointValues values;
  std::vector<std::string> overrides;  // every --set of the point, in order
  std::string scenario_hash;           // of its resolved scenario
};

/// The local pool's last run (sweep.json "last_run"), for bench/sweep.sh: the points' own time, without
/// the plan and collect.
struct PoolRun {
  int jobs = 0;
  int64_t points_run = 0, failed = 0;
  double pool_wall_sec = 0;
};

/// A point's row of the collected results (sweep.json "results"); its metrics in sweep.csv's order, NaN
/// (null) where it has none, the counts (IsCountMetric) written as integers.
struct PointResult {
  std::string name;
  int index = 0;
  PointState status = PointState::kPending;
  std::string error;
  PointValues values;  // every swept key, "" where the point has none
  std::vector<std::pair<std::string, double>> metrics;
};

/// What `collect` gathered: a row per point and the counts (sweep.json "results", "done", "failed", "pending").
struct SweepResults {
  std::vector<PointResult> results;
  int done = 0, failed = 0, pending = 0;
};

/// sweep.json.
struct SweepPlan {
  std::string sweep_file;  // absolute
  std::string base;        // absolute
  std::string mrvs_version, git_describe;
  std::string lcm_url;  // "" for LCM's default (absent from the plans of early versions)
  std::vector<std::string> swept_keys;
  std::vector<std::string> zip_keys;  // absent from the plans of early versions
  std::vector<std::string> metrics;   // the metric names (collect: this version's)
  std::vector<std::string> analysis;
  std::vector<PlannedPoint> points;
  std::optional<PoolRun> last_run;
  std::optional<SweepResults> collected;  // its keys at the top level of the document

  /// The plan of `points` of `spec`, each run with `lcm_url`.
  static SweepPlan Of(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& lcm_url);
  io::Json ToJson() const;
  /// RunError "WHERE: KEY: WHY" for a document that is not one (WHERE names it: its path, or sweep.json).
  static SweepPlan FromJson(const io::Json& j, const std::string& where);
  /// Reads `path`: its errors name it.
  static SweepPlan Read(const std::string& path);
  /// Writes it to `path` (atomically, io::WriteJson).
  void Write(const std::string& path) const;
};

/// point.json: how a point's run-point ended.
struct PointStatus {
  std::string name;
  int index = 0;
  PointState status = PointState::kFailed;
  int exit_status = 0;  // of its mrvs_run (128 + N: killed by signal N)
  std::string error;    // "" when done
  double wall_sec = 0;
  std::string host;

  io::Json ToJson() const;
  static PointStatus FromJson(const io::Json& j, const std::string& where);
  static PointStatus Read(const std::string& path);
  void Write(const std::string& path) const;
};

/// The point.json of the point folder `point_dir`; none when it has none, or one that cannot be read (a
/// point that never ended, or a file cut or edited): its state is then the summary's alone.
std::optional<PointStatus> ReadPointStatus(const std::string& point_dir);

/// Whether point `i` of the plan of the sweep folder `dir` is done (PointIsDone, by its planned hash).
bool PointIsDone(const SweepPlan& plan, const std::string& dir, size_t i);
/// Why it is not ("" when it is done): WhyNotDone of the point, by its planned hash.
std::string WhyNotDone(const SweepPlan& plan, const std::string& dir, size_t i);

/// Every point's folder with its point.yaml (the resolved scenario, its swept values in the header), then
/// DIR/sweep.json, the plan that run-point, collect and status read. UserError for a folder planned for
/// another sweep file (their points would mix); RunError naming a folder or file that cannot be written.
void WritePlan(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& dir,
               const std::string& lcm_url);

}  // namespace mrvs::experiment
