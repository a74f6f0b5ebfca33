#pragma once
// Parameter sweeps (docs/SWEEP.md): a sweep file names a base scenario, fixed overrides, a grid of keys
// whose values combine, keys whose lists go together (zip) and repeats with seeds. Every point is a full
// scenario, resolved and validated before anything runs, with a stable name and folder
// DIR/points/NAME/. The results of a finished point are the figures of its summary.json.
#include <string>
#include <utility>
#include <vector>

#include "mrvs/scenario/scenario.h"
#include "mrvs/summary/run_summary.h"

namespace mrvs::experiment {

/// A swept key and its values, each as YAML flow text ("0.5", "single_rate", "[1, 3]").
struct SweptKey {
  std::string key;
  std::vector<std::string> values;
};

struct SweepSpec {
  std::string file;                   // the sweep file, as given
  std::string base;                   // the base scenario's path (relative paths: from the sweep file's folder)
  std::vector<std::string> sets;      // "key=value", the sweep's fixed overrides (after the sweep defaults)
  std::vector<SweptKey> grid;         // every combination, the first key slowest
  std::vector<SweptKey> zip;          // lists of one length, taken together
  std::vector<int> seeds;             // repeats: each point once per seed (empty: once, with the scenario's seed)
  std::vector<std::string> analysis;  // derived metrics: "error_ratio", "fig10"
};

/// The analyses a sweep file may name (its `analysis` list).
inline constexpr const char* kErrorRatioAnalysis = "error_ratio";
inline constexpr const char* kFig10Analysis = "fig10";
/// The swept key of the repeats: the scenario's seed.
inline constexpr const char* kSeedKey = "seed";
/// The swept keys of a Fig. 10 sweep: the order k of the sine target and the controller's type.
inline constexpr const char* kOrderKey = "target.order";
inline constexpr const char* kControllerTypeKey = "controller.type";

/// The largest sweep: 10000 points.
inline constexpr size_t kMaxPoints = 10000;

/// Reads and checks a sweep file (strict: unknown keys, wrong types, empty lists, a key swept twice,
/// zip lists of different lengths, a bad analysis name: UserError "<file>: <key> ..."). Points are not
/// resolved here (PlanSweep does).
SweepSpec LoadSweep(const std::string& file);

struct SweepPoint {
  int index = 0;
  std::string name;                                         // "p007-1a2b3c4d"
  std::vector<std::pair<std::string, std::string>> values;  // swept key -> value (flow text), "seed" last
  std::vector<std::string> overrides;                       // every --set of the point, in order
  scenario::Scenario scenario;                              // resolved, output.dir = its folder
  std::string dir;                                          // DIR/points/NAME
};

/// Whether the sweep asks for the analysis `name` (kErrorRatioAnalysis, kFig10Analysis).
bool HasAnalysis(const SweepSpec& spec, const std::string& name);

/// Names of the swept keys in column order: grid keys, zip keys, then "seed" when repeated.
std::vector<std::string> SweptKeys(const SweepSpec& spec);

/// Every point of the sweep, resolved and validated against the base scenario, with folders under
/// `out_dir`. A point that does not load is a UserError naming the point, its values and the loader's
/// message (which names the key, the value and the rule).
std::vector<SweepPoint> PlanSweep(const SweepSpec& spec, const std::string& out_dir);

/// The figures of one finished point (its run folder), as columns of sweep.csv; NaN where the summary has
/// none. With "error_ratio" among the analyses, also E_R of the run (from errors.csv) and of the exact
/// linear model, over [t_s, t_s + k T0] with k = target.order (a sine target), and the floor that the
/// feature error alone sets: its RMS on the target plane over the sine's RMS.
struct PointMetrics {
  std::vector<std::pair<std::string, double>> values;
};
std::vector<std::string> MetricNames(const SweepSpec& spec);
/// Metrics that are the same on every machine and every rerun (all but the speed figures).
bool IsDeterministicMetric(const std::string& name);
/// Metrics that count (frames_*): integers in sweep.json, as summary.json has them.
bool IsCountMetric(const std::string& name);
PointMetrics CollectPoint(const SweepSpec& spec, const SweepPoint& point, const summary::RunSummary& sum);

/// E_R of eq (28) from a run's errors.csv: sqrt(int |e|^2 dt / int |p_WO - c|^2 dt) over [t0, t1], c the
/// target's centre, trapezoidal at the arm period. RunError if the file lacks the window.
double RunErrorRatio(const std::string& errors_csv, const std::array<double, 2>& center_m, double t0, double t1);

/// Whether a run folder holds a complete summary of this very scenario (resolved hash), so that the point
/// can be skipped when a sweep is resumed.
bool PointIsDone(const SweepPoint& point);
/// Why the point is not done, in one line ("" when it is): its summary missing, unreadable, incomplete,
/// of another scenario, without its processes' exit status, or a file it lists missing.
std::string WhyNotDone(const SweepPoint& point);

}  // namespace mrvs::experiment
