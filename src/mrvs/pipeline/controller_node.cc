#include "mrvs/pipeline/controller_node.h"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/periods.h"
#include "mrvs/control/design.h"
#include "mrvs/control/run_timing.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/video.h"
#include "mrvs/pipeline/metrics.h"
#include "mrvs/pipeline/plant_model.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/pipeline/world_view.h"
#include "mrvs/scenario/target.h"
#include "mrvs/vision/camera_model.h"

namespace mrvs::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

std::string FormatCell(double v) { return FormatDouble(v); }

double MicrosSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// Arm steps from the frame start at which input slot j (0-based) begins: round(mu_j Ty / h).
std::vector<int> SlotStartSteps(const std::vector<double>& mu, int steps_per_frame) {
  std::vector<int> start;
  for (size_t j = 0; j + 1 < mu.size(); ++j) start.push_back(static_cast<int>(std::lround(mu[j] * steps_per_frame)));
  return start;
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

}  // namespace

ControllerNode::ControllerNode(const scenario::Scenario& s, ControllerOptions options)
    : s_(s), opt_(std::move(options)) {}

RunResult ControllerNode::Run(FrameSource& frames) {
  const auto& T = s_.timing;
  const control::RunTiming timing =
      control::RunTiming::Of(T, s_.controller.type, s_.duration_sec, s_.controller.switch_time_sec);
  const double Ty = timing.output_period_sec, h = timing.arm_period_sec;
  const int frames_total = timing.frames;
  const int steps_per_frame = timing.steps_per_frame;
  const int delay_steps = timing.delay_steps;

  // Design (UserError here, before any file is written), once for both axes and the summary.
  std::optional<control::ControllerDesign> own_design;
  if (!opt_.design) own_design = DesignVisualController(s_);
  const control::ControllerDesign& design = opt_.design ? *opt_.design : *own_design;
  std::unique_ptr<control::Controller> axis[2] = {MakeVisualAxisController(s_, design, 0),
                                                  MakeVisualAxisController(s_, design, 1)};
  const int N = axis[0]->num_inputs();
  const std::vector<int> slot_start = SlotStartSteps(axis[0]->mu(), steps_per_frame);
  const std::vector<bool> pre = axis[0]->pre_slots();  // slots decided one frame ahead (delay)

  arm::ArmSimulator arm(s_.arm, h);
  const Eigen::Vector2d p_WC0 = arm.state().p_WC_m;
  const vision::CameraModel camera(s_.camera);
  const scenario::TargetTrajectory target(s_.target);

  RunResult result;
  result.frames_total = frames_total;

  std::vector<std::string> frame_cols = {"frame",     "t_capture_sec", "valid",    "u_px",     "v_px",     "u_true_px",
                                         "v_true_px", "area_px",       "e_meas_x", "e_meas_y", "e_true_x", "e_true_y"};
  for (const char* a : {"x", "y"})
    for (int j = 1; j <= N; ++j) frame_cols.push_back(std::string("u_") + a + "_" + std::to_string(j));
  for (const char* c : {"d_hat_x", "d_hat_y", "switched", "reason"}) frame_cols.push_back(c);

  io::CsvWriter errors_csv(opt_.out_dir + "/errors.csv",
                           {"t_sec", "p_WO_x", "p_WO_y", "p_WC_x", "p_WC_y", "e_x", "e_y", "x_ref_x", "x_ref_y",
                            "q1_rad", "q2_rad", "tau1_nm", "tau2_nm", "tau_dist_hat1_nm", "tau_dist_hat2_nm"});
  io::CsvWriter frames_csv(opt_.out_dir + "/frames.csv", frame_cols);
  io::CsvWriter timing_csv(opt_.out_dir + "/timing.csv", {"frame", "render_us", "extract_us", "encode_us", "control_us",
                                                          "arm_us", "roundtrip_us", "log_us", "world_video_us"});
  std::unique_ptr<io::VideoWriter> world_video;
  std::unique_ptr<WorldView> world_view;
  if (opt_.video) {
    world_video = std::make_unique<io::VideoWriter>(opt_.out_dir + "/world.mp4", 1.0 / Ty,
                                                    cv::Size(WorldView::kWidth, WorldView::kHeight));
    world_view = std::make_unique<WorldView>(s_);
  }

  ErrorSamples samples;
  samples.t_sec.reserve(static_cast<size_t>(frames_total * steps_per_frame + 1));
  samples.e_x.reserve(samples.t_sec.capacity());
  samples.e_y.reserve(samples.t_sec.capacity());
  std::vector<double> stage[8];  // render, extract, encode, control, arm, roundtrip, log, world video
  int valid_frames = 0, dropped_frames = 0, invalid_frames = 0;
  double meas_err_sum2 = 0;  // |e_meas - e_true|^2 over valid frames: the measurement noise in metres
  double feature_err_sum2 = 0, feature_err_max = 0;
  int64_t arm_state_seq = 0, input_seq = 0;
  const int arm_state_every =
      s_.pipeline.arm_state_period_sec > 0 ? std::max(1, WholePeriods(s_.pipeline.arm_state_period_sec, h)) : 0;

  // Commands x_ref of the current frame's N slots, per axis; the pre slots of the next frame.
  Eigen::MatrixXd u_cur(2, N), u_next(2, N);
  for (int a = 0; a < 2; ++a) {
    u_cur.row(a).setConstant(p_WC0[a]);
    u_next.row(a) = axis[a]->initial_inputs().transpose();
  }
  auto apply_step = [&](int a, const Eigen::VectorXd& decided, bool this_frame) {
    for (int j = 0; j < N; ++j) {
      if (pre[static_cast<size_t>(j)])
        u_next(a, j) = decided[j];
      else if (this_frame)
        u_cur(a, j) = decided[j];
    }
  };
  std::vector<double> row(frame_cols.size() - 1);

  const auto wall_start = Clock::now();
  auto last_progress = wall_start;
  std::vector<float> lateness_us;              // --realtime: of every arm step against its deadline
  Clock::time_point pace_origin = wall_start;  // --realtime: wall time of t = 0
  if (opt_.realtime) lateness_us.reserve(static_cast<size_t>(frames_total) * static_cast<size_t>(steps_per_frame));
  auto log_error_row = [&](double t, const Eigen::Vector2d& x_ref) {
    const arm::ArmState& st = arm.state();
    const Eigen::Vector2d p_WO = target.Position(t);
    const Eigen::Vector2d e = p_WO - st.p_WC_m;
    errors_csv.Row({t, p_WO.x(), p_WO.y(), st.p_WC_m.x(), st.p_WC_m.y(), e.x(), e.y(), x_ref.x(), x_ref.y(),
                    st.q_rad[0], st.q_rad[1], st.tau_nm[0], st.tau_nm[1], st.tau_dist_hat_nm[0],
                    st.tau_dist_hat_nm[1]});
    samples.t_sec.push_back(t);
    samples.e_x.push_back(e.x());
    samples.e_y.push_back(e.y());
    if (world_view) world_view->AddError(t, e.norm());
  };

  try {
    for (int i = 0; i < frames_total; ++i) {
      if (opt_.stop_requested && opt_.stop_requested->load()) throw RunError(StopReason());
      const double t_i = i * Ty;
      if (opt_.realtime && i > 0) PaceTo(pace_origin, t_i);
      const arm::ArmState st = arm.state();

      // 1. Capture.
      mrvs::lcmt_mrvs_capture_request req;
      req.seq = i;
      req.attempt = 0;
      req.t_sec = t_i;
      req.p_WC_m[0] = st.p_WC_m.x();
      req.p_WC_m[1] = st.p_WC_m.y();
      req.theta_rad = st.theta_rad;
      req.depth_m = s_.camera.depth_m;
      const mrvs::lcmt_mrvs_feature f = frames.Capture(req);
      // The paced clock starts with the first image: what the camera's first render costs (its renderer
      // compiles its shaders then) is start-up, not lateness.
      if (i == 0) pace_origin = Clock::now();
      const Eigen::Vector2d e_true = target.Position(t_i) - st.p_WC_m;
      Eigen::Vector2d e_meas(std::nan(""), std::nan(""));
      const bool valid = f.status == mrvs::lcmt_mrvs_feature::STATUS_VALID;
      if (valid) {
        e_meas = camera.WorkspaceError(Eigen::Vector2d(f.u_px, f.v_px), st.theta_rad);
        ++valid_frames;
        meas_err_sum2 += (e_meas - e_true).squaredNorm() / 2.0;  // per axis
        const double fe = std::hypot(f.u_px - f.u_true_px, f.v_px - f.v_true_px);
        feature_err_sum2 += fe * fe;
        feature_err_max = std::max(feature_err_max, fe);
      } else if (f.status == mrvs::lcmt_mrvs_feature::STATUS_DROPPED) {
        ++dropped_frames;
      } else {
        ++invalid_frames;
      }

      // 2. Simulate the frame at the arm period; the measurement reaches the controllers at i Ty + Td.
      for (int j = 0; j < N; ++j)
        if (pre[static_cast<size_t>(j)]) u_cur.col(j) = u_next.col(j);
      double control_us = 0, arm_us = 0, log_us = 0;
      bool measured = false;
      for (int k = 0; k < steps_per_frame; ++k) {
        if (!measured && k >= delay_steps) {
          measured = true;
          const auto tc = Clock::now();
          for (int a = 0; a < 2; ++a) apply_step(a, axis[a]->Step(valid ? e_meas[a] : 0.0, valid), true);
          control_us += MicrosSince(tc);
        }
        int slot = 0;
        while (slot + 1 < N && k >= slot_start[static_cast<size_t>(slot + 1)]) ++slot;
        const Eigen::Vector2d x_ref = u_cur.col(slot);
        const double t = t_i + k * h;
        const auto tl = Clock::now();
        log_error_row(t, x_ref);
        log_us += MicrosSince(tl);
        if (opt_.publish_input && k == slot_start[static_cast<size_t>(slot)]) {  // slot `slot` starts to act
          mrvs::lcmt_mrvs_input m;
          m.seq = input_seq++;
          m.t_sec = t;
          m.frame = i;
          m.slot = slot + 1;
          for (int a = 0; a < 2; ++a) {
            m.x_ref_m[a] = x_ref[a];
            m.d_hat_m[a] = axis[a]->disturbance_estimate();
          }
          opt_.publish_input(m);
        }
        if (arm_state_every > 0 && opt_.publish_arm_state && (i * steps_per_frame + k) % arm_state_every == 0) {
          const arm::ArmState& a = arm.state();
          mrvs::lcmt_mrvs_arm_state m;
          m.seq = arm_state_seq++;
          m.t_sec = t;
          for (int j = 0; j < 2; ++j) {
            m.q_rad[j] = a.q_rad[j];
            m.qd_rad_per_sec[j] = a.qd_rad_per_sec[j];
            m.tau_nm[j] = a.tau_nm[j];
            m.tau_dist_hat_nm[j] = a.tau_dist_hat_nm[j];
            m.p_WC_m[j] = a.p_WC_m[j];
            m.x_ref_m[j] = x_ref[j];
            m.e_m[j] = target.Position(t)[j] - a.p_WC_m[j];
          }
          opt_.publish_arm_state(m);
        }
        if (opt_.realtime) {  // each arm step at its own wall-clock time: how late it starts
          if (k > 0) PaceTo(pace_origin, t);
          lateness_us.push_back(static_cast<float>(MicrosSince(pace_origin) - 1e6 * t));
        }
        const auto ta = Clock::now();
        arm.Step(x_ref);
        arm_us += MicrosSince(ta);
      }
      if (!measured) {  // Td == Ty: the measurement arrives exactly at the next frame's start
        const auto tc = Clock::now();
        for (int a = 0; a < 2; ++a) apply_step(a, axis[a]->Step(valid ? e_meas[a] : 0.0, valid), false);
        control_us += MicrosSince(tc);
      }

      // 3. Log the frame.
      const auto tl = Clock::now();
      size_t c = 0;
      row[c++] = i;
      row[c++] = t_i;
      row[c++] = valid ? 1 : 0;
      row[c++] = valid ? f.u_px : std::nan("");
      row[c++] = valid ? f.v_px : std::nan("");
      row[c++] = f.u_true_px;
      row[c++] = f.v_true_px;
      row[c++] = f.area_px;
      row[c++] = e_meas.x();
      row[c++] = e_meas.y();
      row[c++] = e_true.x();
      row[c++] = e_true.y();
      for (int a = 0; a < 2; ++a)
        for (int j = 0; j < N; ++j) row[c++] = u_cur(a, j);
      row[c++] = axis[0]->disturbance_estimate();
      row[c++] = axis[1]->disturbance_estimate();
      row[c++] = axis[0]->switched() ? 1 : 0;
      std::vector<std::string> cells;
      cells.reserve(frame_cols.size());
      for (double v : row) cells.push_back(std::isnan(v) ? "nan" : FormatCell(v));
      cells.push_back(valid ? "" : f.reason);  // quoted by the writer where needed (RFC 4180)
      frames_csv.TextRow(cells);
      log_us += MicrosSince(tl);

      double world_us = 0;
      if (world_video) {
        const auto tw = Clock::now();
        // The scene at the capture instant t_i (the camera pose of the request).
        world_video->Write(world_view->Draw(
            {t_i, st.q_rad, st.p_WC_m, target.Position(t_i), st.theta_rad, valid, axis[0]->switched()}));
        world_us = MicrosSince(tw);
      }
      timing_csv.Row({static_cast<double>(i), f.render_time_us, f.extract_time_us, f.encode_time_us, control_us, arm_us,
                      frames.last_transport_us(), log_us, world_us});
      const double vals[8] = {f.render_time_us, f.extract_time_us,          f.encode_time_us, control_us,
                              arm_us,           frames.last_transport_us(), log_us,           world_us};
      for (int k = 0; k < 8; ++k) stage[k].push_back(vals[k]);
      result.frames_done = i + 1;
      if (opt_.progress && (Clock::now() - last_progress > std::chrono::milliseconds(200) || i + 1 == frames_total)) {
        last_progress = Clock::now();
        const double wall = std::chrono::duration<double>(last_progress - wall_start).count();
        const double sim = (i + 1) * Ty;
        std::fprintf(opt_.progress, "\r  t = %.2f / %.2f s, frame %d of %d, |e| = %.3f mm, %.1fx real time\033[K", sim,
                     s_.duration_sec, i + 1, frames_total, 1e3 * e_true.norm(), wall > 0 ? sim / wall : 0.0);
        std::fflush(opt_.progress);
      }
      if (i % 25 == 0) {  // a crash of this process loses at most one second of logs
        errors_csv.Flush();
        frames_csv.Flush();
        timing_csv.Flush();
      }
    }
    // The final sample at t = duration.
    log_error_row(frames_total * Ty, u_cur.col(N - 1));
    result.complete = true;
  } catch (const RunError& e) {
    result.error = e.what();
  }
  const double wall_sec = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (opt_.progress) {  // the line goes: what follows is the summary
    std::fprintf(opt_.progress, "\r\033[K");
    std::fflush(opt_.progress);
  }
  // A write error found only now (the last flush, the encoder's end) still ends the run as failed and
  // leaves the summary below.
  auto close = [&](auto& w) {
    try {
      w.Close();
    } catch (const RunError& e) {
      if (result.error.empty()) result.error = e.what();
      result.complete = false;
    }
  };
  close(errors_csv);
  close(frames_csv);
  close(timing_csv);
  if (world_video) close(*world_video);

  // Summary.
  const double sim_sec = result.frames_done * Ty;
  io::Json sum = io::Json::object();
  sum["scenario"] = s_.name;
  sum["scenario_file"] = s_.file;
  sum["scenario_hash"] = s_.resolved_hash;
  sum["run_id"] = opt_.run_id;
  sum["controller"] = control::ControllerTypeName(s_.controller.type);
  // Rejection points of the design: t = i Ty + nu_k Ty (every Ty / M for uniform timing; Ty for single rate).
  io::Json rejection = io::Json::array();
  for (double nu : timing.nu) rejection.push_back(nu);
  sum["timing"] = {{"output_period_sec", Ty},
                   {"input_period_sec", T.input_period_sec},
                   {"arm_period_sec", h},
                   {"measurement_delay_sec", T.measurement_delay_sec},
                   {"N", N},
                   {"M", timing.M},
                   {"nu", rejection},
                   {"base_period_sec", s_.controller.base_period_sec}};
  sum["complete"] = result.complete;
  sum["error"] = result.error;
  sum["frames_total"] = frames_total;
  sum["frames_done"] = result.frames_done;
  sum["frames_valid"] = valid_frames;
  sum["frames_dropped"] = dropped_frames;
  sum["frames_invalid"] = invalid_frames;
  sum["feature_error_rms_px"] = valid_frames ? std::sqrt(feature_err_sum2 / valid_frames) : 0.0;
  sum["feature_error_max_px"] = feature_err_max;
  sum["measurement_error_rms_m"] = valid_frames ? std::sqrt(meas_err_sum2 / valid_frames) : 0.0;
  {
    // What the design says about noise: for the feedforward controller, the RMS error of the latched
    // feedforward per unit RMS measurement noise (the least-squares latch of docs/CONTROL.md).
    io::Json design_json = io::Json::object();
    if (design.feedforward) {
      design_json["estimator_noise_gain"] = design.feedforward->estimator_noise_gain;
      design_json["estimator_residual"] = design.feedforward->estimator_residual;
      design_json["switch_frame"] = design.feedforward->switch_frame;
    }
    sum["design"] = design_json;
  }
  const double switch_time = s_.controller.type == control::ControllerType::kMultirateFeedforwardRepetitive
                                 ? s_.controller.switch_time_sec
                                 : -1;
  if (!samples.t_sec.empty())
    sum["errors"] = ToJson(ComputeErrorMetrics(samples, s_.controller.base_period_sec, Ty, switch_time));
  sum["simulated_sec"] = sim_sec;
  sum["wall_sec"] = wall_sec;
  sum["realtime_factor"] = wall_sec > 0 ? sim_sec / wall_sec : 0.0;
  sum["realtime_paced"] = opt_.realtime;
  if (opt_.realtime && !lateness_us.empty()) {
    // Nearest-rank percentiles of how late each arm step started against the wall clock.
    std::vector<float> l = lateness_us;
    std::sort(l.begin(), l.end());
    auto rank = [&](double p) {
      return static_cast<double>(l[std::min(l.size() - 1, static_cast<size_t>(std::ceil(p * l.size())) - 1)]);
    };
    sum["realtime_lateness_us"] = {{"steps", static_cast<long>(l.size())},
                                   {"p50", rank(0.50)},
                                   {"p99", rank(0.99)},
                                   {"max", static_cast<double>(l.back())}};
  }
  io::Json med = io::Json::object();
  const char* names[8] = {"render_us", "extract_us",   "encode_us", "control_us",
                          "arm_us",    "roundtrip_us", "log_us",    "world_video_us"};
  double stage_sum = 0;
  for (int k = 0; k < 8; ++k) {
    const double m = Median(stage[k]);
    med[names[k]] = m;
    stage_sum += m;
  }
  sum["stage_median_us"] = med;
  sum["frame_wall_us"] = result.frames_done ? 1e6 * wall_sec / result.frames_done : 0.0;
  sum["stage_sum_median_us"] = stage_sum;
  sum["frame_retries"] = frames.retries();
  sum["bad_messages"] = frames.bad_messages();
  io::Json bad = io::Json::object();
  for (const auto& [channel, n] : frames.bad_messages_by_channel()) bad[channel] = n;
  sum["bad_messages_by_channel"] = bad;
  sum["foreign_messages"] = frames.foreign_messages();
  sum["unsound_answers"] = frames.unsound_answers();
  sum["unsound_frames"] = frames.unsound_frames();
  sum["arm_torque_saturated_steps"] = arm.saturated_steps();
  sum["arm_near_singular_steps"] = arm.near_singular_steps();
  try {
    io::WriteJson(opt_.out_dir + "/summary.json", sum);
  } catch (const RunError& e) {  // the run's own failure, if any, stays the one reported first
    result.error += (result.error.empty() ? "" : "; ") + std::string(e.what());
    result.complete = false;
  }
  return result;
}

}  // namespace mrvs::pipeline
