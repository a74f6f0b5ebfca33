#pragma once
// What `mrvs_sweep collect` gathers from a sweep folder (docs/SWEEP.md): each point's row from its folder
// (its summary.json when it is done, else its point.json), written as sweep.csv, into sweep.json beside the
// plan, as fig10_pipeline.csv for a Fig. 10 sweep, and drawn as the sweep's figures (sweep_figures.h).
#include <string>
#include <vector>

#include "mrvs/experiment/sweep_plan.h"

namespace mrvs::experiment {

struct CollectReport {
  int done = 0, failed = 0, pending = 0;
  std::vector<std::string> failures;  // "NAME: ERROR" (or its state) of each point that ran and is not done
  bool fig10 = false;                 // fig10_pipeline.csv written (analysis fig10)
  std::string plot_error;             // why the figures are not drawn ("" when they are)
};

/// Gathers the sweep folder `dir`, planned as `plan` (its sweep.json): writes DIR/sweep.csv (a row per
/// point: its name, state, swept values, this version's metrics, error), with analysis fig10
/// DIR/fig10_pipeline.csv, DIR/sweep.json (the plan with the results) and the figures. A point is done
/// when PointIsDone (a done one whose figures cannot be read keeps its state, with the reason as its
/// error), otherwise in the state its point.json gives (pending without one; "done" there without a
/// summary of its scenario: failed). RunError naming a file that cannot be written.
CollectReport CollectSweep(const std::string& dir, SweepPlan plan);

}  // namespace mrvs::experiment
