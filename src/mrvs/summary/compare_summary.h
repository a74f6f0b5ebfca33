#pragma once
// compare.json (mrvs_compare --out DIR): the runs compared, their shared time axis and the metrics, as
// typed fields named once (run_summary.cc's Visit functions), for writing and reading alike.
#include <optional>
#include <string>
#include <vector>

#include "mrvs/io/json.h"

namespace mrvs::summary {

/// One run of the comparison.
struct ComparedRunInfo {
  std::string label;  // its column in compare.csv and its key in each metric
  std::string dir;    // absolute
  std::string scenario, controller, scenario_hash;
  bool complete = false;
};

/// The time axis the runs share (mrvs_compare refuses runs whose periods differ).
struct CompareTiming {
  double output_period_sec = 0, input_period_sec = 0, arm_period_sec = 0, measurement_delay_sec = 0;
  double t_first_sec = 0, t_last_sec = 0;  // errors.csv's span
  double steady_window_sec = 0;            // the longest base period T0 of the runs (NaN, written null: none)
};

struct CompareSummary {
  std::string name;  // "a vs b"
  std::vector<ComparedRunInfo> runs;
  CompareTiming timing;
  /// Per metric (in compare.csv's order), per run label: its value (null where a run has none; counts as
  /// integers, as summary.json has them).
  io::Json metrics = io::Json::object();
  std::optional<std::string> plot_error;  // why the overlays could not be drawn

  io::Json ToJson() const;
  /// RunError "compare.json: KEY: REASON" for a value of the wrong kind.
  static CompareSummary FromJson(const io::Json& j);
};

}  // namespace mrvs::summary
