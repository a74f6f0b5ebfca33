#include "mrvs/pipeline/controller_node.h"

#include <sched.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/periods.h"
#include "mrvs/control/design.h"
#include "mrvs/control/run_timing.h"
#include "mrvs/io/json.h"
#include "mrvs/pipeline/frame_stepper.h"
#include "mrvs/pipeline/run_logger.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/pipeline/visual_controller.h"
#include "mrvs/scenario/target.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"

namespace mrvs::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

// The time on CLOCK_MONOTONIC (libstdc++'s steady_clock), comparable between the processes of a machine.
double MonotonicSec(Clock::time_point t) { return std::chrono::duration<double>(t.time_since_epoch()).count(); }

double MicrosSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// Sleeps until origin + t on the monotonic clock (an absolute deadline: no drift from the time spent
// between calls), or returns at once when that time has passed.
void PaceTo(std::chrono::steady_clock::time_point origin, double t_sec) {
  const auto deadline =
      origin + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t_sec));
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count();
  struct timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// --realtime: the thread that paces the arm steps wakes at each deadline ahead of the camera's renderer and
// the encoders that share the cores: first in line (SCHED_FIFO, when the process may), woken without the
// kernel's default 50 us timer slack. Says what it got.
std::string EnterRealtimeScheduling() {
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  sched_param p{};
  p.sched_priority = kRealtimePacingPriority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) return fmt::format("SCHED_FIFO priority {}", kRealtimePacingPriority);
  return fmt::format("SCHED_OTHER: SCHED_FIFO refused: {}", std::strerror(errno));
}

// What the node does at every arm step besides the physics: the error log, the input and arm-state
// messages, and (--realtime) the wall-clock pacing with each step's lateness.
//
// --realtime runs the simulation a frame ahead of the wall clock: a frame's steps are simulated as soon as
// its measurement is in (their messages kept), then played out, each step's messages published at its own
// deadline, while the camera already renders the next frame (its pose is known once this frame is
// simulated). So no step waits for a render or a round trip; it waits only for its deadline.
class StepActions final : public ArmStepObserver {
 public:
  StepActions(const ControllerOptions& opt, const scenario::TargetTrajectory& target, RunLogger& log,
              int arm_state_every)
      : opt_(opt), target_(target), log_(log), arm_state_every_(arm_state_every) {}

  void BeforeArmStep(const ArmStep& step, const arm::ArmState& a) override {
    const auto tl = Clock::now();
    log_.ErrorRow(step.t_sec, target_.Position(step.t_sec), step.x_ref, a);
    log_us_ += MicrosSince(tl);
    Played& p = opt_.realtime ? NextPlayed() : now_;
    p.t_sec = step.t_sec;
    p.has_input = opt_.publish_input && step.slot_starts;  // the slot's input starts to act
    if (p.has_input) {
      mrvs::lcmt_mrvs_input& m = p.input;
      m.seq = input_seq_++;
      m.t_sec = step.t_sec;
      m.frame = step.frame;
      m.slot = step.slot + 1;
      for (int k = 0; k < 2; ++k) {
        m.x_ref_m[k] = step.x_ref[k];
        m.d_hat_m[k] = step.disturbance_estimate[k];
      }
    }
    const int64_t arm_step = static_cast<int64_t>(step.frame) * steps_per_frame_ + step.step_in_frame;
    p.has_arm_state = arm_state_every_ > 0 && opt_.publish_arm_state && arm_step % arm_state_every_ == 0;
    if (p.has_arm_state) {
      mrvs::lcmt_mrvs_arm_state& m = p.arm_state;
      m.seq = arm_state_seq_++;
      m.t_sec = step.t_sec;
      const Eigen::Vector2d p_WO = target_.Position(step.t_sec);
      for (int j = 0; j < 2; ++j) {
        m.q_rad[j] = a.q_rad[j];
        m.qd_rad_per_sec[j] = a.qd_rad_per_sec[j];
        m.tau_nm[j] = a.tau_nm[j];
        m.tau_dist_hat_nm[j] = a.tau_dist_hat_nm[j];
        m.p_WC_m[j] = a.p_WC_m[j];
        m.x_ref_m[j] = step.x_ref[j];
        m.e_m[j] = p_WO[j] - a.p_WC_m[j];
      }
    }
    if (!opt_.realtime) Publish(now_);
  }

  void set_steps_per_frame(int n, int frames) {
    steps_per_frame_ = n;
    if (opt_.realtime) {
      lateness_us_.reserve(static_cast<size_t>(frames) * static_cast<size_t>(n));
      frame_.resize(static_cast<size_t>(n));
    }
  }
  /// --realtime: publishes the frame's steps, each at its deadline, and measures how late each starts.
  /// The paced clock starts with the first step: what the first image costs (the camera's renderer
  /// compiles its shaders then) is start-up, not lateness.
  void PlayOut() {
    for (size_t k = 0; k < played_; ++k) {
      const Played& p = frame_[k];
      if (lateness_us_.empty())
        pace_origin_ = Clock::now();
      else
        PaceTo(pace_origin_, p.t_sec);
      lateness_us_.push_back(static_cast<float>(MicrosSince(pace_origin_) - 1e6 * p.t_sec));
      Publish(p);
    }
    played_ = 0;
  }
  /// The error log's wall time since the last call.
  double TakeLogUs() {
    const double us = log_us_;
    log_us_ = 0;
    return us;
  }
  const std::vector<float>& lateness_us() const { return lateness_us_; }

 private:
  // One arm step's messages.
  struct Played {
    double t_sec = 0;
    bool has_input = false, has_arm_state = false;
    mrvs::lcmt_mrvs_input input;
    mrvs::lcmt_mrvs_arm_state arm_state;
  };
  Played& NextPlayed() {
    if (played_ == frame_.size()) frame_.emplace_back();
    return frame_[played_++];
  }
  void Publish(const Played& p) const {
    if (p.has_input) opt_.publish_input(p.input);
    if (p.has_arm_state) opt_.publish_arm_state(p.arm_state);
  }

  const ControllerOptions& opt_;
  const scenario::TargetTrajectory& target_;
  RunLogger& log_;
  const int arm_state_every_;
  int steps_per_frame_ = 0;
  int64_t arm_state_seq_ = 0, input_seq_ = 0;
  double log_us_ = 0;
  Played now_;                                    // lockstep: the step's messages, published at once
  std::vector<Played> frame_;                     // --realtime: the frame's steps, simulated, to be played
  size_t played_ = 0;                             // how many of frame_ hold this frame's steps
  Clock::time_point pace_origin_ = Clock::now();  // --realtime: wall time of t = 0
  std::vector<float> lateness_us_;                // --realtime: of every arm step against its deadline
};

// The frames' counts and the measurement's quality, accumulated frame by frame.
struct FrameStatistics {
  int valid = 0, dropped = 0, invalid = 0;
  double meas_err_sum2 = 0;  // |e_meas - e_true|^2 / 2 over valid frames: the measurement noise in metres
  double feature_err_sum2 = 0, feature_err_max = 0;  // |feature - true centre| in pixels
  std::array<std::vector<double>, summary::kStageCount> stage_us;

  void Add(const FrameRecord& r, const Eigen::Vector2d& e_true, const summary::StageTimes& us) {
    const mrvs::lcmt_mrvs_feature& f = r.feature;
    if (r.valid) {
      ++valid;
      meas_err_sum2 += (r.e_meas - e_true).squaredNorm() / 2.0;  // per axis
      const double fe = std::hypot(f.u_px - f.u_true_px, f.v_px - f.v_true_px);
      feature_err_sum2 += fe * fe;
      feature_err_max = std::max(feature_err_max, fe);
    } else if (f.status == mrvs::lcmt_mrvs_feature::STATUS_DROPPED) {
      ++dropped;
    } else {
      ++invalid;
    }
    for (int k = 0; k < summary::kStageCount; ++k)
      stage_us[static_cast<size_t>(k)].push_back(us[static_cast<size_t>(k)]);
  }
};

}  // namespace

ControllerNode::ControllerNode(const scenario::Scenario& s, ControllerOptions options)
    : s_(s), opt_(std::move(options)) {}

// The wall-clock cost of each stage of a frame (timing.csv, the summary's medians).
summary::StageTimes StageTimesOf(const FrameRecord& r, double roundtrip_us, double log_us, double world_us) {
  const mrvs::lcmt_mrvs_feature& f = r.feature;
  summary::StageTimes us{};
  us[static_cast<size_t>(summary::Stage::kRender)] = f.render_time_us;
  us[static_cast<size_t>(summary::Stage::kExtract)] = f.extract_time_us;
  us[static_cast<size_t>(summary::Stage::kEncode)] = f.encode_time_us;
  us[static_cast<size_t>(summary::Stage::kControl)] = r.control_us;
  us[static_cast<size_t>(summary::Stage::kArm)] = r.arm_us;
  us[static_cast<size_t>(summary::Stage::kRoundtrip)] = roundtrip_us;
  us[static_cast<size_t>(summary::Stage::kLog)] = log_us;
  us[static_cast<size_t>(summary::Stage::kWorldVideo)] = world_us;
  return us;
}

// The progress line on a terminal, rewritten in place.
void PrintProgress(std::FILE* out, int frames_done, int frames_total, double Ty, double duration_sec, double e_m,
                   double wall_sec) {
  const double sim = frames_done * Ty;
  fmt::print(out, "\r  t = {:.2f} / {:.2f} s, frame {} of {}, |e| = {:.3f} mm, {:.1f}x real time\033[K", sim,
             duration_sec, frames_done, frames_total, 1e3 * e_m, wall_sec > 0 ? sim / wall_sec : 0.0);
  std::fflush(out);
}

// What the frame loop measured, for the summary: the run's timing as designed, the frames, the error
// figures, the speed and the stages, the bus's counts and the arm's.
struct LoopOutcome {
  const scenario::Scenario& s;
  const control::RunTiming& timing;
  const control::ControllerDesign& design;
  FrameStepper& stepper;
  const FrameStatistics& stats;
  RunLogger& log;
  StepActions& actions;
  FrameSource& frames;
  const RunResult& result;
  bool realtime;
  const std::string& scheduling;
  Clock::time_point wall_start, wall_end;
};

summary::LoopFigures LoopFiguresOf(const LoopOutcome& in) {
  const double Ty = in.timing.output_period_sec;
  const int frames_total = in.timing.frames;
  const double wall_sec = std::chrono::duration<double>(in.wall_end - in.wall_start).count();
  summary::LoopFigures l;
  l.scenario_file = in.s.file;
  l.controller = control::ControllerTypeName(in.s.controller.type);
  l.timing = {Ty,
              in.s.timing.input_period_sec,
              in.timing.arm_period_sec,
              in.s.timing.measurement_delay_sec,
              in.stepper.num_inputs(),
              in.timing.M,
              in.timing.nu,
              in.s.controller.base_period_sec};
  l.frames_total = frames_total;
  l.frames_valid = in.stats.valid;
  l.frames_dropped = in.stats.dropped;
  l.frames_invalid = in.stats.invalid;
  // Over the valid frames; none (NaN, null in summary.json) without one: there is nothing to measure.
  const double nan = std::nan("");
  l.feature_error_rms_px = in.stats.valid ? std::sqrt(in.stats.feature_err_sum2 / in.stats.valid) : nan;
  l.feature_error_max_px = in.stats.valid ? in.stats.feature_err_max : nan;
  l.measurement_error_rms_m = in.stats.valid ? std::sqrt(in.stats.meas_err_sum2 / in.stats.valid) : nan;
  if (in.design.feedforward) {
    l.design = summary::SummaryDesign{in.design.feedforward->estimator_noise_gain,
                                      in.design.feedforward->estimator_residual, in.design.feedforward->switch_frame};
  }
  const double switch_instant = in.s.controller.type == control::ControllerType::kMultirateFeedforwardRepetitive
                                    ? in.timing.switch_instant_sec
                                    : -1;
  if (!in.log.samples().t_sec.empty())
    l.errors = summary::ComputeErrorMetrics(in.log.samples(), in.s.controller.base_period_sec, switch_instant);
  l.simulated_sec = in.result.frames_done * Ty;
  l.wall_sec = wall_sec;
  l.loop_start_monotonic_sec = MonotonicSec(in.wall_start);
  l.loop_end_monotonic_sec = MonotonicSec(in.wall_end);
  l.realtime_paced = in.realtime;
  if (in.realtime && !in.actions.lateness_us().empty())
    l.realtime_lateness_us = summary::Lateness::Of(in.actions.lateness_us());
  if (in.realtime) l.realtime_scheduling = in.scheduling;
  l.loop_scheduling = in.scheduling;
  for (int k = 0; k < summary::kStageCount; ++k)
    l.stage_median_us[static_cast<size_t>(k)] = summary::Median(in.stats.stage_us[static_cast<size_t>(k)]);
  l.frame_wall_us = in.result.frames_done ? 1e6 * wall_sec / in.result.frames_done : 0.0;
  l.frame_retries = in.frames.retries();
  l.bad_messages = in.frames.bad_messages();
  l.bad_messages_by_channel = in.frames.bad_messages_by_channel();
  l.foreign_messages = in.frames.foreign_messages();
  l.unsound_answers = in.frames.unsound_answers();
  l.unsound_frames = in.frames.unsound_frames();
  l.arm_torque_saturated_steps = in.stepper.arm().saturated_steps();
  l.arm_near_singular_steps = in.stepper.arm().near_singular_steps();
  return l;
}

namespace {

// A run whose controller never had a measurement is no run of the visual loop, however its error looks.
void FailWithoutMeasurement(RunResult* result, const std::string& last_invalid_reason) {
  result->complete = false;
  result->error = fmt::format(
      "the camera saw the target in none of the {} frames (the last: {}): the controller never had a measurement",
      result->frames_total, last_invalid_reason.empty() ? "no reason given" : last_invalid_reason);
}

}  // namespace

RunResult ControllerNode::Run(FrameSource& frames) {
  const control::RunTiming timing =
      control::RunTiming::Of(s_.timing, s_.controller.type, s_.duration_sec, s_.controller.switch_time_sec);
  const double Ty = timing.output_period_sec;
  const int frames_total = timing.frames;

  // Design (UserError here, before any file is written), once for both axes and the summary.
  std::optional<control::ControllerDesign> own_design;
  if (!opt_.design) own_design = DesignVisualController(s_);
  const control::ControllerDesign& design = opt_.design ? *opt_.design : *own_design;
  FrameStepper stepper(s_, design, timing);
  const scenario::TargetTrajectory target(s_.target);

  RunResult result;
  result.frames_total = frames_total;
  RunLogger log(s_, opt_.out_dir, stepper.num_inputs(), opt_.video,
                static_cast<size_t>(frames_total) * static_cast<size_t>(timing.steps_per_frame) + 1);
  const int arm_state_every = s_.pipeline.arm_state_period_sec > 0
                                  ? std::max(1, WholePeriods(s_.pipeline.arm_state_period_sec, timing.arm_period_sec))
                                  : 0;
  StepActions actions(opt_, target, log, arm_state_every);
  actions.set_steps_per_frame(timing.steps_per_frame, frames_total);
  FrameStatistics stats;

  if (opt_.wait_for_frames) {
    try {
      opt_.wait_for_frames();
    } catch (...) {
      log.Discard();  // a run with no frame leaves no empty logs behind
      throw;
    }
  }
  if (opt_.on_loop_start) opt_.on_loop_start();
  // Only this thread (the world view's and the logs' threads have started already, with the default).
  const std::string scheduling = opt_.realtime ? EnterRealtimeScheduling() : EnterCriticalPathScheduling();
  const auto wall_start = Clock::now();
  auto last_progress = wall_start;
  std::string last_invalid_reason;  // of the last frame without a measurement
  try {
    for (int i = 0; i < frames_total; ++i) {
      if (opt_.stop_requested && opt_.stop_requested->load()) throw RunError(StopReason());
      const double t_i = i * Ty;
      const FrameRecord& r = stepper.Step(i, frames, &actions);
      // --realtime: the camera renders frame i + 1 while frame i plays out (StepActions).
      if (opt_.realtime && i + 1 < frames_total) frames.Send(stepper.Request(i + 1));
      const Eigen::Vector2d p_WO = target.Position(t_i);
      const Eigen::Vector2d e_true = p_WO - r.at_capture.p_WC_m;

      const auto tl = Clock::now();
      if (!r.valid) last_invalid_reason = r.feature.reason;
      log.FrameRow(r, e_true);
      const double log_us = actions.TakeLogUs() + MicrosSince(tl);
      const double world_us = log.DrawWorld(r, p_WO);
      const summary::StageTimes us = StageTimesOf(r, frames.last_transport_us(), log_us, world_us);
      log.TimingRow(i, us);
      stats.Add(r, e_true, us);
      result.frames_done = i + 1;
      if (opt_.progress && (Clock::now() - last_progress > std::chrono::milliseconds(200) || i + 1 == frames_total)) {
        last_progress = Clock::now();
        PrintProgress(opt_.progress, i + 1, frames_total, Ty, s_.duration_sec, e_true.norm(),
                      std::chrono::duration<double>(last_progress - wall_start).count());
      }
      log.EndFrame(i);
      if (opt_.realtime) actions.PlayOut();
    }
    // The final sample at t = duration.
    const double t_end = frames_total * Ty;
    log.ErrorRow(t_end, target.Position(t_end), stepper.final_input(), stepper.arm().state());
    result.complete = true;
  } catch (const RunError& e) {
    result.error = e.what();
  }
  if (result.complete && stats.valid == 0) FailWithoutMeasurement(&result, last_invalid_reason);
  const auto wall_end = Clock::now();
  if (opt_.on_loop_end) {
    try {
      opt_.on_loop_end(result.complete, result.error, result.frames_done * Ty);
    } catch (const std::exception&) {  // told again by the caller, after the files
    }
  }
  if (opt_.progress) {  // the line goes: what follows is the summary
    fmt::print(opt_.progress, "\r\033[K");
    std::fflush(opt_.progress);
  }
  // A write error found only now (the last flush, the encoder's end) still ends the run as failed and
  // leaves the summary below.
  const std::string close_error = log.Close();
  if (!close_error.empty()) {
    if (result.error.empty()) result.error = close_error;
    result.complete = false;
  }

  summary::RunSummary sum;
  sum.scenario = s_.name;
  sum.scenario_hash = s_.resolved_hash;
  sum.run_id = opt_.run_id;
  sum.complete = result.complete;
  sum.error = result.error;
  sum.frames_done = result.frames_done;
  sum.loop = LoopFiguresOf({s_, timing, design, stepper, stats, log, actions, frames, result, opt_.realtime, scheduling,
                            wall_start, wall_end});
  try {
    io::WriteJson(summary::InRun(opt_.out_dir, summary::RunFile::kSummary), sum.ToJson());
  } catch (const RunError& e) {  // the run's own failure, if any, stays the one reported first
    result.error += (result.error.empty() ? "" : "; ") + std::string(e.what());
    result.complete = false;
  }
  if (opt_.on_files_written) {
    try {
      opt_.on_files_written(result.complete);
    } catch (const std::exception&) {
    }
  }
  return result;
}

}  // namespace mrvs::pipeline
