#include "mrvs/summary/run_summary.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <type_traits>
#include <utility>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/io/json_fields.h"
#include "mrvs/summary/compare_summary.h"
#include "mrvs/summary/run_folder.h"

namespace mrvs::summary {

const std::array<const char*, kStageCount> kStageNames = {"render_us", "extract_us",   "encode_us", "control_us",
                                                          "arm_us",    "roundtrip_us", "log_us",    "world_video_us"};

// summary.json's parts, each field named once for writing and reading (io/json_fields.h). In this
// namespace, not an unnamed one, so that the archives find them by argument-dependent lookup.

// The stages' medians, by their names in the order of Stage.
constexpr auto kVisitStages = [](auto& a, StageTimes& t) {
  for (int i = 0; i < kStageCount; ++i) a(kStageNames[static_cast<size_t>(i)], t[static_cast<size_t>(i)]);
};

template <class A>
void Visit(A& a, SummaryTiming& t) {
  a("output_period_sec", t.output_period_sec);
  a("input_period_sec", t.input_period_sec);
  a("arm_period_sec", t.arm_period_sec);
  a("measurement_delay_sec", t.measurement_delay_sec);
  a("N", t.N);
  a("M", t.M);
  a("nu", t.nu);  // rejection points t = i Ty + nu_k Ty (every Ty / M for uniform timing; Ty for single rate)
  a("base_period_sec", t.base_period_sec);
}

template <class A>
void Visit(A& a, SummaryDesign& d) {
  a("estimator_noise_gain", d.estimator_noise_gain);
  a("estimator_residual", d.estimator_residual);
  a("switch_frame", d.switch_frame);
}

template <class A>
void Visit(A& a, Lateness& l) {
  a("steps", l.steps);
  a("p50", l.p50);
  a("p99", l.p99);
  a("max", l.max);
}

template <class A>
void Visit(A& a, ErrorMetrics& m) {
  a("steady_rms_m", m.steady_rms_m);
  a("steady_rms_x_m", m.steady_rms_x_m);
  a("steady_rms_y_m", m.steady_rms_y_m);
  a("steady_max_m", m.steady_max_m);
  a("initial_error_m", m.initial_error_m);
  a("peak_error_m", m.peak_error_m);
  a("settle_band_m", m.settle_band_m);
  a("settle_time_sec", m.settle_time_sec);
  if (A::kReading || m.switch_instant_sec >= 0) {  // the feedforward controller's switch
    a("switch_instant_sec", m.switch_instant_sec);
    a("error_at_switch_m", m.error_at_switch_m);
    a("peak_after_switch_m", m.peak_after_switch_m);
    a("settle_after_switch_sec", m.settle_after_switch_sec);
  }
}

template <class A>
void Visit(A& a, LoopFigures& l) {
  a("scenario_file", l.scenario_file);
  a("controller", l.controller);
  a("timing", l.timing);
  a("frames_total", l.frames_total);
  a("frames_valid", l.frames_valid);
  a("frames_dropped", l.frames_dropped);
  a("frames_invalid", l.frames_invalid);
  a("feature_error_rms_px", l.feature_error_rms_px);
  a("feature_error_max_px", l.feature_error_max_px);
  a("measurement_error_rms_m", l.measurement_error_rms_m);
  a("design", l.design);
  a("errors", l.errors);
  a("simulated_sec", l.simulated_sec);
  a("wall_sec", l.wall_sec);
  a("loop_start_monotonic_sec", l.loop_start_monotonic_sec);
  a("loop_end_monotonic_sec", l.loop_end_monotonic_sec);
  a.Derived("realtime_factor", l.realtime_factor());
  a("realtime_paced", l.realtime_paced);
  a("realtime_lateness_us", l.realtime_lateness_us);
  a("realtime_scheduling", l.realtime_scheduling);
  a("loop_scheduling", l.loop_scheduling);
  a("stage_median_us", l.stage_median_us, kVisitStages);
  a("frame_wall_us", l.frame_wall_us);
  a.Derived("stage_sum_median_us", l.stage_sum_median_us());
  a("frame_retries", l.frame_retries);
  a("bad_messages", l.bad_messages);
  a("bad_messages_by_channel", l.bad_messages_by_channel);
  a("foreign_messages", l.foreign_messages);
  a("unsound_answers", l.unsound_answers);
  a("unsound_frames", l.unsound_frames);
  a("arm_torque_saturated_steps", l.arm_torque_saturated_steps);
  a("arm_near_singular_steps", l.arm_near_singular_steps);
}

template <class A>
void Visit(A& a, ProcessUsage& u) {
  a("cpu_sec", u.cpu_sec);
  a("peak_rss_mb", u.peak_rss_mb);
}

template <class A>
void Visit(A& a, LinearFigures& l) {
  a("errors_csv", l.errors_csv);
  a("steady_rms_m", l.steady_rms_m);
  a("steady_max_m", l.steady_max_m);
}

template <class A>
void Visit(A& a, CommandPhases& p) {
  a("before_loop_sec", p.before_loop_sec);
  a("loop_sec", p.loop_sec);
  a("after_loop_sec", p.after_loop_sec);
}

template <class A>
void Visit(A& a, Resources& r) {
  a("camera", r.camera);
  a("controller", r.controller);
  a("report", r.report);
  a("linear_wall_sec", r.linear_wall_sec);
  a("launcher", r.launcher);
  a("total_cpu_sec", r.total_cpu_sec);
}

template <class A>
void Visit(A& a, LcmLogFigures& l) {
  a("file", l.file);
  a("complete", l.complete);
  a("messages", l.messages);
  a("messages_by_channel", l.messages_by_channel);
  a("missing", l.missing);
  a("kernel_drops", l.kernel_drops);
  a("receive_buffer_bytes", l.receive_buffer_bytes);
  a("error", l.error);
}

template <class A>
void Visit(A& a, CameraSummary& c) {
  a("ok", c.ok);
  a("error", c.error);
  a("run_id", c.run_id);
  a("frames_rendered", c.frames_rendered);
  a("requests", c.requests);
  a("repeated_requests", c.repeated_requests);
  a("unsound_requests", c.unsound_requests);
  a("bad_messages", c.bad_messages);
  a("bad_messages_by_channel", c.bad_messages_by_channel);
  a("foreign_messages", c.foreign_messages);
  a("cpu_sec", c.cpu_sec);
  a("peak_rss_mb", c.peak_rss_mb);
  a("scheduling", c.scheduling);
  a("camera_id", c.camera_id);
}

template <class A>
void Visit(A& a, LinearErrors& e) {
  a("steady_window_sec", e.steady_window_sec);
  a("steady_rms_m", e.steady_rms_m);
  a("steady_rms_x_m", e.steady_rms_x_m);
  a("steady_rms_y_m", e.steady_rms_y_m);
  a("steady_rms_sampled_m", e.steady_rms_sampled_m);
  a("steady_max_m", e.steady_max_m);
  a("steady_max_at_rejection_points_m", e.steady_max_at_rejection_points_m);
  a("initial_error_m", e.initial_error_m);
  a("peak_error_m", e.peak_error_m);
  a("switch_instant_sec", e.switch_instant_sec);
}

template <class A>
void Visit(A& a, LinearSummary& l) {
  a("scenario", l.scenario);
  a("scenario_file", l.scenario_file);
  a("scenario_hash", l.scenario_hash);
  a("kind", l.kind);
  a("controller", l.controller);
  a("timing", l.timing);
  a("initial_p_WC_m", l.initial_p_WC_m);
  a("missing_frames", l.missing_frames);
  a("errors", l.errors);
  a("provenance", l.provenance);
}

template <class A>
void Visit(A& a, ComparedRunInfo& r) {
  a("label", r.label);
  a("dir", r.dir);
  a("scenario", r.scenario);
  a("controller", r.controller);
  a("scenario_hash", r.scenario_hash);
  a("complete", r.complete);
}

template <class A>
void Visit(A& a, CompareTiming& t) {
  a("output_period_sec", t.output_period_sec);
  a("input_period_sec", t.input_period_sec);
  a("arm_period_sec", t.arm_period_sec);
  a("measurement_delay_sec", t.measurement_delay_sec);
  a("t_first_sec", t.t_first_sec);
  a("t_last_sec", t.t_last_sec);
  a("steady_window_sec", t.steady_window_sec);
}

template <class A>
void Visit(A& a, CompareSummary& c) {
  a("name", c.name);
  a("runs", c.runs);
  a("timing", c.timing);
  a("metrics", c.metrics);
  a("plot_error", c.plot_error);
}

template <class A>
void Visit(A& a, RunSummary& s) {
  a("scenario", s.scenario);
  a("scenario_hash", s.scenario_hash);
  a("run_id", s.run_id);
  a("complete", s.complete);
  a("error", s.error);
  a("frames_done", s.frames_done);
  a.Inline("frames_total", s.loop);  // the frame loop's figures, at the top level
  a("camera", s.camera);
  a("run_wall_sec", s.run_wall_sec);
  a("provenance", s.provenance);
  a("exit_status", s.exit_status);
  a("linear", s.linear);
  if (s.linear) a.Derived("steady_rms_vs_linear", s.steady_rms_vs_linear());
  a("files", s.files);
  a("resources", s.resources);
  a("command_wall_sec", s.command_wall_sec);
  a("command_phases", s.command_phases);
  a("plot_error", s.plot_error);
  a("lcm_log", s.lcm_log);
}

Lateness Lateness::Of(std::vector<float> l) {
  std::sort(l.begin(), l.end());
  auto rank = [&](double p) {
    return static_cast<double>(l[std::min(l.size() - 1, static_cast<size_t>(std::ceil(p * l.size())) - 1)]);
  };
  return {static_cast<int64_t>(l.size()), rank(0.50), rank(0.99), static_cast<double>(l.back())};
}

double LoopFigures::stage_sum_median_us() const {
  return std::accumulate(stage_median_us.begin(), stage_median_us.end(), 0.0);
}

io::Json CameraSummary::ToJson() const { return io::FieldWriter::Document(*this); }

CameraSummary CameraSummary::FromJson(const io::Json& j) {
  return io::FieldReader::Document<CameraSummary>(j, FileName(RunFile::kCameraSummary));
}

io::Json LinearSummary::ToJson() const { return io::FieldWriter::Document(*this); }

LinearSummary LinearSummary::FromJson(const io::Json& j) {
  return io::FieldReader::Document<LinearSummary>(j, FileName(RunFile::kSummary));
}

std::string LcmLogFigures::Describe() const {
  std::string text = fmt::format("{}: {} messages of the run", file, messages);
  if (complete) return text + ", none lost";
  text += "; INCOMPLETE:";
  if (missing > 0) text += fmt::format(" {} messages never reached it", missing);
  if (kernel_drops > 0)
    text += fmt::format("{} {} datagrams dropped for want of room in its {:.0f} MiB receive buffer",
                        missing > 0 ? ";" : "", kernel_drops, static_cast<double>(receive_buffer_bytes) / (1 << 20));
  if (!error.empty()) text += (missing > 0 || kernel_drops > 0 ? "; " : " ") + error;
  return text;
}

double RunSummary::steady_rms_vs_linear() const {
  if (!linear || !loop || !loop->errors) return std::nan("");
  return loop->errors->steady_rms_m / linear->steady_rms_m;
}

io::Json CompareSummary::ToJson() const { return io::FieldWriter::Document(*this); }

CompareSummary CompareSummary::FromJson(const io::Json& j) {
  return io::FieldReader::Document<CompareSummary>(j, "compare.json");
}

io::Json RunSummary::ToJson() const { return io::FieldWriter::Document(*this); }

RunSummary RunSummary::FromJson(const io::Json& j) {
  return io::FieldReader::Document<RunSummary>(j, FileName(RunFile::kSummary));
}

RunSummary RunSummary::Read(const std::string& path) {
  try {
    return FromJson(io::ReadJson(path, kMaxSummaryBytes));
  } catch (const RunError& e) {
    throw RunError(path + ": " + e.what());
  }
}

std::string RunSummary::BriefReport() const {
  std::string out;
  const auto to = std::back_inserter(out);
  if (loop && loop->errors) {
    const ErrorMetrics& e = *loop->errors;
    fmt::format_to(to, "  steady-state error (last {:.3g} s): RMS {:.3f} mm, max {:.3f} mm",
                   loop->timing.base_period_sec, 1e3 * e.steady_rms_m, 1e3 * e.steady_max_m);
    if (linear) fmt::format_to(to, "   (exact linear model: RMS {:.3f} mm)", 1e3 * linear->steady_rms_m);
    const bool settled = !std::isnan(e.settle_time_sec);
    fmt::format_to(
        to, "\n  transient: initial {:.1f} mm, peak {:.1f} mm, {}\n", 1e3 * e.initial_error_m, 1e3 * e.peak_error_m,
        settled ? fmt::format("settled (|e| <= {:.2f} mm) after {:.2f} s", 1e3 * e.settle_band_m, e.settle_time_sec)
                : fmt::format("never settled (the steady state's band, |e| <= {:.2f} mm, holds the peak)",
                              1e3 * e.settle_band_m));
    if (e.switch_instant_sec >= 0)
      fmt::format_to(to, "  switch at {:.2f} s: error before {:.1f} mm, peak after {:.1f} mm{}\n", e.switch_instant_sec,
                     1e3 * e.error_at_switch_m, 1e3 * e.peak_after_switch_m,
                     settled ? fmt::format(", settled {:.2f} s after it", e.settle_after_switch_sec) : "");
  }
  if (loop) {
    const LoopFigures& l = *loop;
    fmt::format_to(to, "  frames: {} of {} done, {} valid, {} dropped, {} invalid; feature error RMS {:.3f} px\n",
                   frames_done, l.frames_total, l.frames_valid, l.frames_dropped, l.frames_invalid,
                   l.feature_error_rms_px);
    fmt::format_to(
        to,
        "  speed: {:.2f} s simulated in {:.2f} s ({:.1f}x real time); median frame {:.0f} us, stages sum {:.0f} us\n",
        l.simulated_sec, l.wall_sec, l.realtime_factor(), l.frame_wall_us, l.stage_sum_median_us());
    if (l.realtime_lateness_us)
      fmt::format_to(to,
                     "  pacing: each arm step started after its wall-clock time by p50 {:.0f} us, p99 {:.0f} us, max "
                     "{:.0f} us{}\n",
                     l.realtime_lateness_us->p50, l.realtime_lateness_us->p99, l.realtime_lateness_us->max,
                     l.realtime_scheduling ? fmt::format(" ({})", *l.realtime_scheduling) : "");
    if (command_wall_sec && resources)
      fmt::format_to(to, "  whole command: {:.2f} s ({:.1f}x real time){}, {:.2f} CPU seconds over all its processes\n",
                     *command_wall_sec, l.simulated_sec / *command_wall_sec,
                     command_phases ? fmt::format(": {:.2f} s before the loop, {:.2f} s after it",
                                                  command_phases->before_loop_sec, command_phases->after_loop_sec)
                                    : "",
                     resources->total_cpu_sec);
  }
  if (loop || camera) {
    fmt::format_to(to,
                   "  bus: run {}, {} re-requests; bad messages {} (controller), {} (camera); foreign messages {} "
                   "(controller), {} (camera)\n",
                   run_id, loop ? loop->frame_retries : 0, loop ? loop->bad_messages : 0,
                   camera ? camera->bad_messages : 0, loop ? loop->foreign_messages : 0,
                   camera ? camera->foreign_messages : 0);
    if (camera && camera->camera_id && !camera->camera_id->empty())
      fmt::format_to(to, "  camera: {} (its camera.mp4 stays on its host)\n", *camera->camera_id);
  }
  if (!error.empty()) fmt::format_to(to, "  error: {}\n", error);
  if (camera && !camera->error.empty()) fmt::format_to(to, "  camera: {}\n", camera->error);
  return out;
}

}  // namespace mrvs::summary
