#pragma once
// The files of a sweep folder (mrvs_sweep run --out DIR), those that a point's folder (points/NAME/, a
// run folder) holds beside the run's own, and a comparison's (mrvs_compare --out DIR): their names and what each holds,
// from the "sweep" section of the run folder's table, scripts/plot/run_folder.json (embedded at build time, read by
// report.py beside itself), as run_folder.h names a run's. Every place that writes or reads a sweep's file names it
// through here: mrvs_sweep, the experiment library, the page script.
//
// A name may hold parts that vary from file to file, each written "{part}" ("{metric}_vs_{key}.svg"):
// InSweep fills them in, Matches tells whether a file name is one of them.
#include <string>
#include <utility>
#include <vector>

namespace mrvs::summary {

/// A file (or folder) of a sweep folder.
enum class SweepFile {
  kPlan,             // sweep.json
  kTable,            // sweep.csv
  kPage,             // sweep.html
  kMetricFigure,     // {metric}_vs_{key}.svg
  kFig10Table,       // fig10_pipeline.csv
  kFig10Figure,      // fig10_pipeline.svg
  kPoints,           // points/ (a run folder per point)
  kCameraWorkers,    // camera_workers/
  kWorkerLog,        // camera_workers/slot{slot}.log
  kLaterWorkerLog,   // camera_workers/slot{slot}-{start}.log
  kSlurm,            // slurm/
  kSlurmScript,      // slurm/array.sbatch
  kSlurmJob,         // slurm/job_id
  kSlurmTaskOutput,  // slurm/task_{task}.out
};

/// A file that a point's folder holds beside its run's files (summary/run_folder.h).
enum class PointFile {
  kScenario,  // point.yaml
  kStatus,    // point.json
  kLog,       // run.log
};

struct SweepFileSpec {
  std::string key;   // the table's key ("plan")
  std::string name;  // "sweep.json"; with a '/' in a folder of the sweep
  std::string what;  // what it holds, for a person
  bool folder = false;
};

/// The parts of a name, "{part}" -> its text: {{"slot", "0"}}.
using NameParts = std::vector<std::pair<std::string, std::string>>;

/// Every file of a sweep folder, in the table's order.
const std::vector<SweepFileSpec>& SweepFiles();
/// What a point's folder holds beside its run's files, in the table's order.
const std::vector<SweepFileSpec>& PointFiles();
/// Names that earlier versions wrote into a sweep folder (removed, never listed as its output).
const std::vector<std::string>& EarlierSweepFiles();

/// The name of `f` in a sweep folder ("sweep.json", "{metric}_vs_{key}.svg").
const std::string& FileName(SweepFile f);
/// The name of `f` in a point's folder ("point.json").
const std::string& FileName(PointFile f);
/// DIR/NAME of `f`, each "{part}" of its name replaced by its text in `parts` (every part given: an
/// invariant).
std::string InSweep(const std::string& dir, SweepFile f, const NameParts& parts = {});
/// DIR/points/NAME: the folder of the point NAME.
std::string PointDir(const std::string& dir, const std::string& point);
/// POINT_DIR/NAME of `f`.
std::string InPoint(const std::string& point_dir, PointFile f);
/// A file of a comparison's folder (mrvs_compare RUN_DIR... --out DIR), from the table's "compare" section.
enum class CompareFile {
  kPage,          // compare.html
  kTable,         // compare.csv
  kSummary,       // compare.json
  kErrorsFigure,  // compare_errors.svg
  kSteadyFigure,  // compare_steady.svg
};
/// Every file of a comparison's folder, in the table's order (the order the console lists them).
const std::vector<SweepFileSpec>& CompareFiles();
/// What earlier versions wrote into a comparison's folder (removed before a comparison).
const std::vector<std::string>& EarlierCompareFiles();
/// The name of `f` in a comparison's folder ("compare.json").
const std::string& FileName(CompareFile f);
/// DIR/NAME of `f`.
std::string InCompare(const std::string& dir, CompareFile f);

/// Whether `name` is `pattern` with some text (perhaps none) for each of its "{part}"s.
bool Matches(const std::string& pattern, const std::string& name);

}  // namespace mrvs::summary
