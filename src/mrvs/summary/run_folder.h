#pragma once
// The files of a run folder (mrvs_run --out DIR): their names, what each holds, and the order in which
// they are listed, from one table, scripts/plot/run_folder.json, which this library embeds at build time
// and the page script (report.py) reads beside itself. Every process that writes or reads a run's file
// names it through here: mrvs_run, mrvs_controller, mrvs_camera, the sweep, mrvs_compare.
#include <string>
#include <vector>

namespace mrvs::summary {

/// A file (or folder) of a run.
enum class RunFile {
  kReport,              // report.html
  kScenario,            // scenario.yaml
  kErrors,              // errors.csv
  kFrames,              // frames.csv
  kTiming,              // timing.csv
  kSummary,             // summary.json
  kCameraVideo,         // camera.mp4
  kWorldVideo,          // world.mp4
  kErrorsFigure,        // errors.svg
  kErrorsSteadyFigure,  // errors_steady.svg
  kCameraSummary,       // camera_summary.json
  kLinear,              // linear/ (the exact linear counterpart, itself a run folder)
};

/// A column of a CSV file of the run.
struct ColumnSpec {
  std::string name;  // "e_x"; "u_x_{j}" stands for u_x_1 .. u_x_N (Columns)
  std::string unit;  // "m", "" for an index, a flag or a text
  std::string what;  // what it holds, for a person
};

struct RunFileSpec {
  RunFile file;
  std::string key;   // the table's key ("errors")
  std::string name;  // "errors.csv"
  std::string what;  // what it holds, for a person
  bool folder = false;
  std::vector<ColumnSpec> columns;  // a CSV file's, in order
};

/// Every file of a run folder, in the table's order (the order the console and summary.json list them).
const std::vector<RunFileSpec>& RunFiles();
/// What earlier versions wrote into a run folder (removed before a run, never listed as its output).
const std::vector<std::string>& EarlierRunFiles();
/// The name of `f` in a run folder ("errors.csv").
const std::string& FileName(RunFile f);
/// DIR/NAME of `f`.
std::string InRun(const std::string& dir, RunFile f);

/// The header of the CSV file `f` (errors.csv, frames.csv, timing.csv), from the table, its "{j}"
/// columns repeated for j = 1 .. inputs_per_frame (frames.csv's N inputs per axis).
std::vector<std::string> Columns(RunFile f, int inputs_per_frame = 0);
/// The exact linear counterpart's errors.csv (linear/, mrvs_analyze simulate): errors.csv's columns up
/// to e_y (it has no arm and no command).
std::vector<std::string> LinearErrorColumns();

/// The columns of errors.csv that its readers use (the time, the target, the error): names of the table,
/// which a test checks.
namespace column {
inline constexpr const char* kTime = "t_sec";
inline constexpr const char* kTargetX = "p_WO_x";
inline constexpr const char* kTargetY = "p_WO_y";
inline constexpr const char* kErrorX = "e_x";
inline constexpr const char* kErrorY = "e_y";
}  // namespace column

}  // namespace mrvs::summary
