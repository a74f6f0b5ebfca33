#pragma once
// What a pipeline run reports, as typed fields: the controller process fills the run's own part, mrvs_run
// adds what only the launcher knows (the camera's report, the exact linear counterpart, each process's
// resources). summary.json (ToJson / FromJson) and the console report (BriefReport) are both made from
// it, so that no figure is read back out of a document by a string key.
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mrvs/io/json.h"
#include "mrvs/summary/metrics.h"

namespace mrvs::summary {

/// The stages of a frame whose wall-clock cost timing.csv logs and the summary gives medians of.
enum class Stage { kRender, kExtract, kEncode, kControl, kArm, kRoundtrip, kLog, kWorldVideo };
inline constexpr int kStageCount = 8;
/// Their names in timing.csv and summary.json ("render_us", ...), in the order of Stage.
extern const std::array<const char*, kStageCount> kStageNames;
using StageTimes = std::array<double, kStageCount>;

/// The run's timing as designed (Sec. 2: Ty, Tu, the arm period, Td; N = Ty / Tu, M rejection points
/// at t = i Ty + nu_k Ty).
struct SummaryTiming {
  // NaN until set: a summary.json that lacks one of them reads it as NaN, not as a period of 0.
  double output_period_sec = std::numeric_limits<double>::quiet_NaN(),
         input_period_sec = std::numeric_limits<double>::quiet_NaN(),
         arm_period_sec = std::numeric_limits<double>::quiet_NaN(),
         measurement_delay_sec = std::numeric_limits<double>::quiet_NaN();
  int N = 0, M = 0;
  std::vector<double> nu;
  double base_period_sec = 0;  // T0 of the target's motion
};

/// What the feedforward design says about noise (docs/CONTROL.md); absent for the other controllers.
struct SummaryDesign {
  double estimator_noise_gain = 0, estimator_residual = 0;
  int switch_frame = 0;
};

/// Nearest-rank percentiles of how late each arm step started against the wall clock (--realtime).
struct Lateness {
  int64_t steps = 0;
  double p50 = 0, p99 = 0, max = 0;
  /// From the lateness of every step, in microseconds (not empty).
  static Lateness Of(std::vector<float> lateness_us);
};

/// What the frame loop measured (absent from the summary of a run that never reached it).
struct LoopFigures {
  std::string scenario_file;
  std::string controller;  // control::ControllerTypeName
  SummaryTiming timing;
  int frames_total = 0;
  int frames_valid = 0, frames_dropped = 0, frames_invalid = 0;
  double feature_error_rms_px = 0, feature_error_max_px = 0;  // |feature - true centre| over valid frames
  double measurement_error_rms_m = 0;                         // |e_meas - e_true| per axis, valid frames
  std::optional<SummaryDesign> design;
  std::optional<ErrorMetrics> errors;  // absent when no error sample was logged
  double simulated_sec = 0, wall_sec = 0;
  // The loop's start and end on the machine's monotonic clock (CLOCK_MONOTONIC, the same in every process
  // of the machine), for mrvs_run's account of the whole command (CommandPhases).
  std::optional<double> loop_start_monotonic_sec, loop_end_monotonic_sec;
  bool realtime_paced = false;
  std::optional<Lateness> realtime_lateness_us;
  /// --realtime: how the paced thread was scheduled ("SCHED_FIFO priority 10", or SCHED_OTHER and why).
  std::optional<std::string> realtime_scheduling;
  /// How the loop's thread was scheduled (pipeline::EnterCriticalPathScheduling; with --realtime the same
  /// as realtime_scheduling).
  std::optional<std::string> loop_scheduling;
  StageTimes stage_median_us{};
  double frame_wall_us = 0;
  int64_t frame_retries = 0, bad_messages = 0, foreign_messages = 0;
  std::map<std::string, int64_t> bad_messages_by_channel;
  int64_t unsound_answers = 0, unsound_frames = 0;
  int64_t arm_torque_saturated_steps = 0, arm_near_singular_steps = 0;

  double realtime_factor() const { return wall_sec > 0 ? simulated_sec / wall_sec : 0.0; }
  double stage_sum_median_us() const;
};

/// camera_summary.json: what the camera process reports of its run. The camera writes the file, or sends
/// the same document in its DONE message to the controller, which writes it (a camera that serves other
/// runs too: a camera server, a pool's worker). summary.json holds it as its "camera".
struct CameraSummary {
  bool ok = false;
  std::string error, run_id;
  int frames_rendered = 0;
  int64_t requests = 0, repeated_requests = 0, unsound_requests = 0;
  int64_t bad_messages = 0;
  std::map<std::string, int64_t> bad_messages_by_channel;
  int64_t foreign_messages = 0;
  /// This run's CPU seconds in the camera's process (all its threads) and the process's peak resident
  /// memory [MB].
  double cpu_sec = 0, peak_rss_mb = 0;
  std::string scheduling;  // how the serving thread was scheduled (pipeline::EnterCriticalPathScheduling)
  /// host:pid of a camera that serves other runs too, whose camera.mp4 stays on its host (added by the
  /// controller that found it).
  std::optional<std::string> camera_id;

  io::Json ToJson() const;
  /// RunError "camera_summary.json: KEY: REASON" for a value of the wrong kind.
  static CameraSummary FromJson(const io::Json& j);
};

/// CPU seconds (user + system) and peak resident memory of a process.
struct ProcessUsage {
  double cpu_sec = 0, peak_rss_mb = 0;
};

/// The exact linear counterpart's steady state (mrvs_run: linear/errors.csv, sampled like the run's).
struct LinearFigures {
  std::string errors_csv;
  double steady_rms_m = 0, steady_max_m = 0;
};

/// The exact linear counterpart's error figures (its summary.json's "errors"): exact from the plant's
/// solution over the steady window [t_end - T0, t_end], and from its samples at the arm period.
struct LinearErrors {
  std::vector<double> steady_window_sec;  // [from, to]
  double steady_rms_m = 0, steady_rms_x_m = 0, steady_rms_y_m = 0;
  double steady_rms_sampled_m = 0, steady_max_m = 0;
  double steady_max_at_rejection_points_m = 0;  // max |e| at the design's rejection points (i + nu) Ty
  double initial_error_m = 0, peak_error_m = 0;
  std::optional<double> switch_instant_sec;  // the feedforward controller's switch
};

/// The exact linear counterpart's summary.json (mrvs_run's linear/, mrvs_analyze simulate).
struct LinearSummary {
  std::string scenario, scenario_file, scenario_hash;
  std::string kind = "exact linear model (mrvs_analyze simulate)";
  std::string controller;  // control::ControllerTypeName
  SummaryTiming timing;
  std::vector<double> initial_p_WC_m;  // the camera's start, the same as the run's
  std::vector<int> missing_frames;     // the frames the scenario drops
  LinearErrors errors;
  std::optional<io::Json> provenance;

  io::Json ToJson() const;
  /// RunError "summary.json: KEY: REASON" for a value of the wrong kind.
  static LinearSummary FromJson(const io::Json& j);
};

/// Where the whole command's time went (mrvs_run): before the frame loop (the processes' start, the
/// camera's renderer set-up), the loop, and after it (the processes' end, the videos' last frames, the
/// summary, the figures, the page). They add up to command_wall_sec.
struct CommandPhases {
  double before_loop_sec = 0, loop_sec = 0, after_loop_sec = 0;
};

/// The whole command's cost (mrvs_run): each process and all together.
struct Resources {
  std::optional<ProcessUsage> camera, controller;  // as each ended (wait4: with the processes it waited for)
  std::optional<ProcessUsage> report;              // the page's Python process (report.py), once it has run
  double linear_wall_sec = 0;                      // the exact linear counterpart, in the launcher
  std::optional<ProcessUsage> launcher;
  double total_cpu_sec = 0;  // the launcher and every process it reaped
};

/// mrvs_run --lcm-log: what the log holds and what it lost (messaging::LogRecorder).
struct LcmLogFigures {
  std::string file;
  int64_t messages = 0;                                // written to the log, on the run's channels
  std::map<std::string, int64_t> messages_by_channel;  // the same, per channel
  int64_t missing = 0;       // messages of the run's senders that never reached the log (their numbering)
  int64_t kernel_drops = 0;  // datagrams the log's socket had no room for
  int64_t receive_buffer_bytes = 0;
  std::string error;  // why the recording failed ("" if it did not)
  bool complete = false;
  /// "FILE: 452 messages, none lost" or what was lost, in one line.
  std::string Describe() const;
};

struct RunSummary {
  // Which run.
  std::string scenario, scenario_hash, run_id;
  bool complete = false;
  std::string error;  // why the run stopped early ("" when complete)
  int frames_done = 0;
  std::optional<LoopFigures> loop;

  // Added by mrvs_run.
  std::optional<CameraSummary> camera;
  std::optional<double> run_wall_sec;
  std::optional<io::Json> provenance;
  std::optional<std::map<std::string, int>> exit_status;  // "camera", "controller"
  std::optional<LinearFigures> linear;
  std::optional<std::vector<std::string>> files;  // the run folder's files
  std::optional<Resources> resources;
  std::optional<double> command_wall_sec;
  std::optional<CommandPhases> command_phases;
  std::optional<std::string> plot_error;
  std::optional<LcmLogFigures> lcm_log;

  /// The run's steady-state RMS over the exact linear counterpart's (NaN when either is missing).
  double steady_rms_vs_linear() const;

  /// summary.json. Keys without a value (an absent part) are left out. Its keys are named once, in
  /// run_summary.cc's Visit functions, for writing and reading alike.
  io::Json ToJson() const;
  /// Reads what ToJson wrote; keys of parts that are absent may be missing. RunError "summary.json: KEY:
  /// REASON" for a value of the wrong kind (KEY a dotted path: "errors.steady_rms_m").
  static RunSummary FromJson(const io::Json& j);
  /// The largest summary.json Read reads, far above any run's (its parts are bounded by the scenario's
  /// limits).
  static constexpr long long kMaxSummaryBytes = 4LL << 20;
  /// Reads a run folder's summary.json (RunError naming the file when it is missing, larger than
  /// kMaxSummaryBytes or unsound).
  static RunSummary Read(const std::string& path);

  /// The console report of the run's figures: steady state (and the linear model's), transient, switch,
  /// frames, speed, pacing, whole command, bus, and the errors of a failed run; lines end with '\n'.
  std::string BriefReport() const;
};

}  // namespace mrvs::summary
