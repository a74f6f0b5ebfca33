#include "mrvs/pipeline/run_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numeric>

#include "mrvs/common/error.h"

namespace mrvs::pipeline {

const std::array<const char*, kStageCount> kStageNames = {"render_us", "extract_us",   "encode_us", "control_us",
                                                          "arm_us",    "roundtrip_us", "log_us",    "world_video_us"};

namespace {

// Reads the members of one JSON object into typed fields: a missing key leaves the field as it is, a
// value of the wrong kind is a RunError naming its path in the document ("errors.steady_rms_m").
class Reader {
 public:
  Reader(const io::Json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (j_.type() != io::Json::Type::kObject) Fail("", "not an object");
  }
  bool Has(const std::string& k) const { return j_.Has(k) && !j_[k].is_null(); }
  Reader Object(const std::string& k) const { return Reader(j_[k], Path(k)); }
  const io::Json& Raw(const std::string& k) const { return j_[k]; }

  // null reads as NaN: JSON has no NaN, and the writer writes a non-finite number as null.
  void Number(const std::string& k, double* v) const {
    if (!j_.Has(k)) return;
    const io::Json& x = j_[k];
    if (x.is_null()) {
      *v = std::nan("");
    } else if (x.type() == io::Json::Type::kNumber) {
      *v = x.AsNumber();
    } else {
      Fail(k, "not a number");
    }
  }
  void Number(const std::string& k, std::optional<double>* v) const {
    if (!j_.Has(k)) return;
    double x = 0;
    Number(k, &x);
    *v = x;
  }
  template <typename Int>
  void Integer(const std::string& k, Int* v) const {
    if (!Has(k)) return;
    double x = 0;
    Number(k, &x);
    if (x != std::floor(x)) Fail(k, "not a whole number");
    *v = static_cast<Int>(x);
  }
  void String(const std::string& k, std::string* v) const {
    if (!j_.Has(k)) return;
    if (j_[k].type() != io::Json::Type::kString) Fail(k, "not a string");
    *v = j_[k].AsString();
  }
  void Bool(const std::string& k, bool* v) const {
    if (!j_.Has(k)) return;
    if (j_[k].type() != io::Json::Type::kBool) Fail(k, "not true or false");
    *v = j_[k].AsBool();
  }
  void Numbers(const std::string& k, std::vector<double>* v) const {
    if (!j_.Has(k)) return;
    const io::Json& a = j_[k];
    if (a.type() != io::Json::Type::kArray) Fail(k, "not a list of numbers");
    v->clear();
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i].type() != io::Json::Type::kNumber) Fail(k, "not a list of numbers");
      v->push_back(a[i].AsNumber());
    }
  }
  template <typename Int>
  void Counts(const std::string& k, std::map<std::string, Int>* v) const {
    if (!j_.Has(k)) return;
    const Reader r = Object(k);
    v->clear();
    for (const auto& [name, value] : r.j_.items()) {
      Int n = 0;
      r.Integer(name, &n);
      (*v)[name] = n;
    }
  }
  [[noreturn]] void Fail(const std::string& k, const std::string& why) const {
    throw RunError("summary.json: " + (k.empty() ? (path_.empty() ? "the document" : path_) : Path(k)) + ": " + why);
  }

 private:
  std::string Path(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  const io::Json& j_;
  std::string path_;
};

template <typename Int>
io::Json Counts(const std::map<std::string, Int>& m) {
  io::Json j = io::Json::Object();
  for (const auto& [k, n] : m) j.Set(k, static_cast<long long>(n));
  return j;
}

io::Json UsageJson(const ProcessUsage& u) {
  return io::Json::Object().Set("cpu_sec", u.cpu_sec).Set("peak_rss_mb", u.peak_rss_mb);
}

ErrorMetrics ReadErrorMetrics(const Reader& r) {
  ErrorMetrics m;
  r.Number("steady_rms_m", &m.steady_rms_m);
  r.Number("steady_rms_x_m", &m.steady_rms_x_m);
  r.Number("steady_rms_y_m", &m.steady_rms_y_m);
  r.Number("steady_max_m", &m.steady_max_m);
  r.Number("initial_error_m", &m.initial_error_m);
  r.Number("peak_error_m", &m.peak_error_m);
  r.Number("settle_band_m", &m.settle_band_m);
  r.Number("settle_time_sec", &m.settle_time_sec);
  r.Number("switch_instant_sec", &m.switch_instant_sec);
  r.Number("error_at_switch_m", &m.error_at_switch_m);
  r.Number("peak_after_switch_m", &m.peak_after_switch_m);
  r.Number("settle_after_switch_sec", &m.settle_after_switch_sec);
  return m;
}

void Appendf(std::string* out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void Appendf(std::string* out, const char* format, ...) {
  va_list ap, again;
  va_start(ap, format);
  va_copy(again, ap);
  const int n = std::vsnprintf(nullptr, 0, format, ap);
  va_end(ap);
  if (n > 0) {
    const size_t at = out->size();
    out->resize(at + static_cast<size_t>(n) + 1);
    std::vsnprintf(out->data() + at, static_cast<size_t>(n) + 1, format, again);
    out->resize(at + static_cast<size_t>(n));
  }
  va_end(again);
}

}  // namespace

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

CameraReport CameraReport::FromJson(const io::Json& j) {
  CameraReport c;
  c.json = j;
  const Reader r(j, "camera");
  r.String("error", &c.error);
  r.String("camera_id", &c.camera_id);
  r.Integer("bad_messages", &c.bad_messages);
  r.Integer("foreign_messages", &c.foreign_messages);
  return c;
}

double RunSummary::steady_rms_vs_linear() const {
  if (!linear || !loop || !loop->errors) return std::nan("");
  return loop->errors->steady_rms_m / linear->steady_rms_m;
}

io::Json RunSummary::ToJson() const {
  io::Json sum = io::Json::Object();
  sum.Set("scenario", scenario);
  if (loop) sum.Set("scenario_file", loop->scenario_file);
  sum.Set("scenario_hash", scenario_hash).Set("run_id", run_id);
  if (loop) {
    const SummaryTiming& t = loop->timing;
    sum.Set("controller", loop->controller);
    // Rejection points of the design: t = i Ty + nu_k Ty (every Ty / M for uniform timing; Ty for single rate).
    sum.Set("timing", io::Json::Object()
                          .Set("output_period_sec", t.output_period_sec)
                          .Set("input_period_sec", t.input_period_sec)
                          .Set("arm_period_sec", t.arm_period_sec)
                          .Set("measurement_delay_sec", t.measurement_delay_sec)
                          .Set("N", t.N)
                          .Set("M", t.M)
                          .Set("nu", io::Json::Numbers(t.nu))
                          .Set("base_period_sec", t.base_period_sec));
  }
  sum.Set("complete", complete).Set("error", error);
  if (loop) sum.Set("frames_total", loop->frames_total);
  sum.Set("frames_done", frames_done);
  if (loop) {
    const LoopFigures& l = *loop;
    sum.Set("frames_valid", l.frames_valid)
        .Set("frames_dropped", l.frames_dropped)
        .Set("frames_invalid", l.frames_invalid);
    sum.Set("feature_error_rms_px", l.feature_error_rms_px).Set("feature_error_max_px", l.feature_error_max_px);
    sum.Set("measurement_error_rms_m", l.measurement_error_rms_m);
    io::Json design = io::Json::Object();
    if (l.design) {
      design.Set("estimator_noise_gain", l.design->estimator_noise_gain)
          .Set("estimator_residual", l.design->estimator_residual)
          .Set("switch_frame", l.design->switch_frame);
    }
    sum.Set("design", design);
    if (l.errors) sum.Set("errors", pipeline::ToJson(*l.errors));
    sum.Set("simulated_sec", l.simulated_sec).Set("wall_sec", l.wall_sec);
    sum.Set("realtime_factor", l.realtime_factor());
    sum.Set("realtime_paced", l.realtime_paced);
    if (l.realtime_lateness_us) {
      const Lateness& r = *l.realtime_lateness_us;
      sum.Set("realtime_lateness_us", io::Json::Object()
                                          .Set("steps", static_cast<long long>(r.steps))
                                          .Set("p50", r.p50)
                                          .Set("p99", r.p99)
                                          .Set("max", r.max));
    }
    io::Json med = io::Json::Object();
    for (int k = 0; k < kStageCount; ++k)
      med.Set(kStageNames[static_cast<size_t>(k)], l.stage_median_us[static_cast<size_t>(k)]);
    sum.Set("stage_median_us", med);
    sum.Set("frame_wall_us", l.frame_wall_us);
    sum.Set("stage_sum_median_us", l.stage_sum_median_us());
    sum.Set("frame_retries", static_cast<long long>(l.frame_retries))
        .Set("bad_messages", static_cast<long long>(l.bad_messages));
    sum.Set("bad_messages_by_channel", Counts(l.bad_messages_by_channel))
        .Set("foreign_messages", static_cast<long long>(l.foreign_messages));
    sum.Set("unsound_answers", static_cast<long long>(l.unsound_answers))
        .Set("unsound_frames", static_cast<long long>(l.unsound_frames));
    sum.Set("arm_torque_saturated_steps", static_cast<long long>(l.arm_torque_saturated_steps))
        .Set("arm_near_singular_steps", static_cast<long long>(l.arm_near_singular_steps));
  }
  if (camera) sum.Set("camera", camera->json);
  if (run_wall_sec) sum.Set("run_wall_sec", *run_wall_sec);
  if (provenance) sum.Set("provenance", *provenance);
  if (!exit_status.empty()) sum.Set("exit_status", Counts(exit_status));
  if (linear) {
    sum.Set("linear", io::Json::Object()
                          .Set("errors_csv", linear->errors_csv)
                          .Set("steady_rms_m", linear->steady_rms_m)
                          .Set("steady_max_m", linear->steady_max_m));
    sum.Set("steady_rms_vs_linear", steady_rms_vs_linear());
  }
  if (!files.empty()) {
    io::Json f = io::Json::Array();
    for (const std::string& name : files) f.Push(name);
    sum.Set("files", f);
  }
  if (resources) {
    io::Json r = io::Json::Object();
    for (const char* p : {"camera", "controller", "plots"})
      if (resources->processes.count(p)) r.Set(p, UsageJson(resources->processes.at(p)));
    r.Set("linear_wall_sec", resources->linear_wall_sec);
    if (resources->processes.count("launcher")) r.Set("launcher", UsageJson(resources->processes.at("launcher")));
    r.Set("total_cpu_sec", resources->total_cpu_sec);
    sum.Set("resources", r);
  }
  if (command_wall_sec) sum.Set("command_wall_sec", *command_wall_sec);
  if (!plot_error.empty()) sum.Set("plot_error", plot_error);
  return sum;
}

RunSummary RunSummary::FromJson(const io::Json& j) {
  const Reader r(j, "");
  RunSummary s;
  r.String("scenario", &s.scenario);
  r.String("scenario_hash", &s.scenario_hash);
  r.String("run_id", &s.run_id);
  r.Bool("complete", &s.complete);
  r.String("error", &s.error);
  r.Integer("frames_done", &s.frames_done);
  if (r.Has("frames_total")) {  // the frame loop ran
    LoopFigures l;
    r.String("scenario_file", &l.scenario_file);
    r.String("controller", &l.controller);
    if (r.Has("timing")) {
      const Reader t = r.Object("timing");
      t.Number("output_period_sec", &l.timing.output_period_sec);
      t.Number("input_period_sec", &l.timing.input_period_sec);
      t.Number("arm_period_sec", &l.timing.arm_period_sec);
      t.Number("measurement_delay_sec", &l.timing.measurement_delay_sec);
      t.Integer("N", &l.timing.N);
      t.Integer("M", &l.timing.M);
      t.Numbers("nu", &l.timing.nu);
      t.Number("base_period_sec", &l.timing.base_period_sec);
    }
    r.Integer("frames_total", &l.frames_total);
    r.Integer("frames_valid", &l.frames_valid);
    r.Integer("frames_dropped", &l.frames_dropped);
    r.Integer("frames_invalid", &l.frames_invalid);
    r.Number("feature_error_rms_px", &l.feature_error_rms_px);
    r.Number("feature_error_max_px", &l.feature_error_max_px);
    r.Number("measurement_error_rms_m", &l.measurement_error_rms_m);
    if (r.Has("design")) {
      const Reader d = r.Object("design");
      if (d.Has("estimator_noise_gain")) {
        SummaryDesign sd;
        d.Number("estimator_noise_gain", &sd.estimator_noise_gain);
        d.Number("estimator_residual", &sd.estimator_residual);
        d.Integer("switch_frame", &sd.switch_frame);
        l.design = sd;
      }
    }
    if (r.Has("errors")) l.errors = ReadErrorMetrics(r.Object("errors"));
    r.Number("simulated_sec", &l.simulated_sec);
    r.Number("wall_sec", &l.wall_sec);
    r.Bool("realtime_paced", &l.realtime_paced);
    if (r.Has("realtime_lateness_us")) {
      const Reader t = r.Object("realtime_lateness_us");
      Lateness lt;
      t.Integer("steps", &lt.steps);
      t.Number("p50", &lt.p50);
      t.Number("p99", &lt.p99);
      t.Number("max", &lt.max);
      l.realtime_lateness_us = lt;
    }
    if (r.Has("stage_median_us")) {
      const Reader m = r.Object("stage_median_us");
      for (int k = 0; k < kStageCount; ++k)
        m.Number(kStageNames[static_cast<size_t>(k)], &l.stage_median_us[static_cast<size_t>(k)]);
    }
    r.Number("frame_wall_us", &l.frame_wall_us);
    r.Integer("frame_retries", &l.frame_retries);
    r.Integer("bad_messages", &l.bad_messages);
    r.Counts("bad_messages_by_channel", &l.bad_messages_by_channel);
    r.Integer("foreign_messages", &l.foreign_messages);
    r.Integer("unsound_answers", &l.unsound_answers);
    r.Integer("unsound_frames", &l.unsound_frames);
    r.Integer("arm_torque_saturated_steps", &l.arm_torque_saturated_steps);
    r.Integer("arm_near_singular_steps", &l.arm_near_singular_steps);
    s.loop = l;
  }
  if (r.Has("camera")) s.camera = CameraReport::FromJson(r.Raw("camera"));
  r.Number("run_wall_sec", &s.run_wall_sec);
  if (r.Has("provenance")) s.provenance = r.Raw("provenance");
  r.Counts("exit_status", &s.exit_status);
  if (r.Has("linear")) {
    const Reader l = r.Object("linear");
    LinearFigures lf;
    l.String("errors_csv", &lf.errors_csv);
    l.Number("steady_rms_m", &lf.steady_rms_m);
    l.Number("steady_max_m", &lf.steady_max_m);
    s.linear = lf;
  }
  if (r.Has("files")) {
    const io::Json& f = r.Raw("files");
    if (f.type() != io::Json::Type::kArray) r.Fail("files", "not a list of names");
    for (size_t i = 0; i < f.size(); ++i) {
      if (f[i].type() != io::Json::Type::kString) r.Fail("files", "not a list of names");
      s.files.push_back(f[i].AsString());
    }
  }
  if (r.Has("resources")) {
    const Reader res = r.Object("resources");
    Resources rs;
    for (const char* p : {"camera", "controller", "plots", "launcher"}) {
      if (!res.Has(p)) continue;
      const Reader u = res.Object(p);
      ProcessUsage pu;
      u.Number("cpu_sec", &pu.cpu_sec);
      u.Number("peak_rss_mb", &pu.peak_rss_mb);
      rs.processes[p] = pu;
    }
    res.Number("linear_wall_sec", &rs.linear_wall_sec);
    res.Number("total_cpu_sec", &rs.total_cpu_sec);
    s.resources = rs;
  }
  r.Number("command_wall_sec", &s.command_wall_sec);
  r.String("plot_error", &s.plot_error);
  return s;
}

RunSummary RunSummary::Read(const std::string& path) {
  try {
    return FromJson(io::ReadJson(path));
  } catch (const RunError& e) {
    throw RunError(path + ": " + e.what());
  }
}

std::string RunSummary::BriefReport() const {
  std::string out;
  if (loop && loop->errors) {
    const ErrorMetrics& e = *loop->errors;
    Appendf(&out, "  steady-state error (last %.3g s): RMS %.3f mm, max %.3f mm", loop->timing.base_period_sec,
            1e3 * e.steady_rms_m, 1e3 * e.steady_max_m);
    if (linear) Appendf(&out, "   (exact linear model: RMS %.3f mm)", 1e3 * linear->steady_rms_m);
    Appendf(&out, "\n  transient: initial %.1f mm, peak %.1f mm, settled (|e| <= %.2f mm) after %.2f s\n",
            1e3 * e.initial_error_m, 1e3 * e.peak_error_m, 1e3 * e.settle_band_m, e.settle_time_sec);
    if (e.switch_instant_sec >= 0)
      Appendf(&out, "  switch at %.2f s: error before %.1f mm, peak after %.1f mm, settled %.2f s after it\n",
              e.switch_instant_sec, 1e3 * e.error_at_switch_m, 1e3 * e.peak_after_switch_m, e.settle_after_switch_sec);
  }
  if (loop) {
    const LoopFigures& l = *loop;
    Appendf(&out, "  frames: %d of %d done, %d valid, %d dropped, %d invalid; feature error RMS %.3f px\n", frames_done,
            l.frames_total, l.frames_valid, l.frames_dropped, l.frames_invalid, l.feature_error_rms_px);
    Appendf(&out, "  speed: %.2f s simulated in %.2f s (%.1fx real time); median frame %.0f us, stages sum %.0f us\n",
            l.simulated_sec, l.wall_sec, l.realtime_factor(), l.frame_wall_us, l.stage_sum_median_us());
    if (l.realtime_lateness_us)
      Appendf(&out,
              "  pacing: each arm step started after its wall-clock time by p50 %.0f us, p99 %.0f us, max %.0f us\n",
              l.realtime_lateness_us->p50, l.realtime_lateness_us->p99, l.realtime_lateness_us->max);
    if (command_wall_sec && resources)
      Appendf(&out, "  whole command: %.2f s (%.1fx real time), %.2f CPU seconds over all its processes\n",
              *command_wall_sec, l.simulated_sec / *command_wall_sec, resources->total_cpu_sec);
  }
  if (loop || camera) {
    const int64_t bad = loop ? loop->bad_messages : 0, foreign = loop ? loop->foreign_messages : 0;
    Appendf(&out,
            "  bus: run %s, %lld re-requests; bad messages %lld (controller), %lld (camera); foreign messages "
            "%lld (controller), %lld (camera)\n",
            run_id.c_str(), static_cast<long long>(loop ? loop->frame_retries : 0), static_cast<long long>(bad),
            static_cast<long long>(camera ? camera->bad_messages : 0), static_cast<long long>(foreign),
            static_cast<long long>(camera ? camera->foreign_messages : 0));
    if (camera && !camera->camera_id.empty())
      Appendf(&out, "  camera: %s (its camera.mp4 stays on its host)\n", camera->camera_id.c_str());
  }
  if (!error.empty()) Appendf(&out, "  error: %s\n", error.c_str());
  if (camera && !camera->error.empty()) Appendf(&out, "  camera: %s\n", camera->error.c_str());
  return out;
}

}  // namespace mrvs::pipeline
