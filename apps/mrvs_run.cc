// mrvs_run: the product as a user meets it. Loads and validates the scenario, makes the output folder,
// starts mrvs_camera serve and mrvs_controller on the same scenario and LCM URL (and lcm-logger with
// --lcm-log), waits for both, draws the plots beside the exact linear counterpart (mrvs_analyze simulate),
// prints a one-screen summary, and exits non-zero if either process failed (stopping the other).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "app_common.h"
#include "mrvs/common/error.h"
#include "mrvs/io/json.h"
#include "mrvs/io/plot.h"
#include "mrvs/pipeline/metrics.h"
#include "mrvs/pipeline/plant_model.h"
#include "mrvs/pipeline/signals.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

struct Child {
  std::string name;
  pid_t pid = -1;
  int status = -1;  // exit code once done; 128 + signal when killed
  bool done = false;
};

std::string SelfDir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw mrvs::RunError("cannot find the mrvs binaries (/proc/self/exe)");
  return p.parent_path().string();
}

Child Spawn(const std::string& name, const std::vector<std::string>& argv, const std::string& log_path) {
  Child c;
  c.name = name;
  c.pid = fork();
  if (c.pid < 0) throw mrvs::RunError("cannot start " + name);
  if (c.pid == 0) {
    if (!log_path.empty()) {
      FILE* f = std::freopen(log_path.c_str(), "w", stdout);
      (void)f;
    }
    setpgid(0, 0);  // its own group: a terminal's Ctrl-C reaches mrvs_run, which forwards it
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execv(a[0], a.data());
    std::fprintf(stderr, "mrvs_run: error: cannot execute %s\n", argv[0].c_str());
    _exit(127);
  }
  return c;
}

bool Poll(Child& c) {
  if (c.done) return true;
  int st = 0;
  const pid_t r = waitpid(c.pid, &st, WNOHANG);
  if (r == c.pid) {
    c.done = true;
    c.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  }
  return c.done;
}

void Signal(Child& c, int sig) {
  if (!c.done && c.pid > 0) kill(c.pid, sig);
}

// Waits for all children. When one fails, the others get `grace_sec` to notice and finish on their own
// (they finalise their files), then SIGTERM, then SIGKILL. SIGINT to mrvs_run is forwarded.
void WaitAll(std::vector<Child*> children, double grace_sec, const std::atomic<bool>& stop) {
  bool forwarded = false;
  Clock::time_point failed_at{};
  bool failed = false, termed = false;
  while (true) {
    bool all = true;
    for (Child* c : children) {
      if (!Poll(*c)) all = false;
      else if (c->status != 0 && !failed) {
        failed = true;
        failed_at = Clock::now();
      }
    }
    if (all) return;
    if (stop.load() && !forwarded) {
      for (Child* c : children) Signal(*c, SIGINT);
      forwarded = true;
      failed = true;
      failed_at = Clock::now();
    }
    if (failed) {
      const double since = std::chrono::duration<double>(Clock::now() - failed_at).count();
      if (since > grace_sec && !termed) {
        for (Child* c : children) Signal(*c, SIGTERM);
        termed = true;
      }
      if (since > grace_sec + 5.0)
        for (Child* c : children) Signal(*c, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

double Num(const mrvs::io::Json& j, const std::string& k) { return j.Has(k) ? j[k].AsNumber() : std::nan(""); }

}  // namespace

int Run(const mrvs::cli::Args& args) {
  using namespace mrvs;
  const auto s = apps::LoadScenario(args);
  // The visual controller's design is part of the scenario's validity (a bad design: exit 2, now).
  pipeline::MakeVisualAxisController(s, 0);
  if (apps::ReportCheck(args, s)) return 0;
  const std::string out = apps::OutputDir(args, s);
  const auto& stop = pipeline::InstallStopSignals();
  const std::string bin = SelfDir();
  const std::string run_id = s.resolved_hash + "-" + std::to_string(getpid());
  const std::string url = args.Value("lcm-url");

  std::vector<std::string> common = {"--config", args.config, "--out", out, "--run-id", run_id};
  for (const auto& set : args.sets) {
    common.push_back("--set");
    common.push_back(set);
  }
  if (!url.empty()) {
    common.push_back("--lcm-url");
    common.push_back(url);
  }
  // Remove what a previous run left, so that no stale file passes for this run's output.
  for (const char* f : {"errors.csv", "frames.csv", "timing.csv", "summary.json", "camera_summary.json", "camera.mp4",
                        "world.mp4", "errors.png", "errors_steady.png"})
    fs::remove(fs::path(out) / f);

  const auto t0 = Clock::now();
  Child logger;
  const std::string lcm_log = args.Value("lcm-log");
  if (!lcm_log.empty()) {
    std::vector<std::string> la = {"/usr/bin/lcm-logger", "-f", "-q"};
    if (!url.empty()) la.push_back("--lcm-url=" + url);
    la.push_back(lcm_log);
    if (!fs::exists(la[0])) throw RunError("--lcm-log needs lcm-logger (Debian package liblcm-bin)");
    logger = Spawn("lcm-logger", la, "");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // subscribed before the first message
  }
  std::vector<std::string> cam = {bin + "/mrvs_camera", "serve"};
  cam.insert(cam.end(), common.begin(), common.end());
  std::vector<std::string> ctl = {bin + "/mrvs_controller"};
  ctl.insert(ctl.end(), common.begin(), common.end());
  if (args.Has("realtime")) ctl.push_back("--realtime");
  Child camera = Spawn("mrvs_camera", cam, "");
  Child controller = Spawn("mrvs_controller", ctl, "");
  WaitAll({&camera, &controller}, s.pipeline.peer_timeout_sec + 2.0, stop);
  if (!lcm_log.empty()) {
    Signal(logger, SIGINT);
    WaitAll({&logger}, 3.0, stop);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();

  // Merge what the camera reported into the summary, and compare with the exact linear counterpart.
  const std::string summary_path = out + "/summary.json";
  io::Json summary = fs::exists(summary_path) ? io::ReadJson(summary_path) : io::Json::Object();
  if (fs::exists(out + "/camera_summary.json")) summary.Set("camera", io::ReadJson(out + "/camera_summary.json"));
  summary.Set("run_wall_sec", wall);
  summary.Set("exit_status", io::Json::Object().Set("camera", camera.status).Set("controller", controller.status));
  const bool ok = camera.status == 0 && controller.status == 0 && !stop.load();
  std::string plot_note;
  if (ok && s.output.plots) {
    const std::string linear = out + "/linear";
    std::vector<std::string> an = {bin + "/mrvs_analyze", "simulate", "--config", args.config, "--out", linear};
    for (const auto& set : args.sets) {
      an.push_back("--set");
      an.push_back(set);
    }
    Child analyze = Spawn("mrvs_analyze", an, out + "/linear.log");
    WaitAll({&analyze}, 120.0, stop);
    if (analyze.status == 0 && fs::exists(linear + "/errors.csv")) {
      const auto lin = pipeline::ComputeErrorMetrics(pipeline::ReadErrorSamples(linear + "/errors.csv"),
                                                     s.controller.base_period_sec, s.timing.output_period_sec, -1);
      summary.Set("linear", io::Json::Object()
                                .Set("errors_csv", linear + "/errors.csv")
                                .Set("steady_rms_m", lin.steady_rms_m)
                                .Set("steady_max_m", lin.steady_max_m));
      const double run_rms = summary.Has("errors") ? Num(summary["errors"], "steady_rms_m") : std::nan("");
      summary.Set("steady_rms_vs_linear", run_rms / lin.steady_rms_m);
      try {
        io::RunPlotScript("run_errors.py", {out, linear + "/errors.csv"});
      } catch (const RunError& e) {
        plot_note = e.what();
      }
    } else {
      plot_note = "mrvs_analyze simulate failed (see " + out + "/linear.log)";
    }
  }
  if (!plot_note.empty()) summary.Set("plot_error", plot_note);
  io::WriteJson(summary_path, summary);

  // One screen.
  std::printf("mrvs_run: %s (%s), %s\n", s.name.c_str(), control::ControllerTypeName(s.controller.type),
              ok ? "complete" : "FAILED");
  if (summary.Has("errors")) {
    const auto& e = summary["errors"];
    std::printf("  steady-state error (last %.3g s): RMS %.3f mm, max %.3f mm", s.controller.base_period_sec,
                1e3 * Num(e, "steady_rms_m"), 1e3 * Num(e, "steady_max_m"));
    if (summary.Has("linear"))
      std::printf("   (exact linear model: RMS %.3f mm)", 1e3 * Num(summary["linear"], "steady_rms_m"));
    std::printf("\n  transient: initial %.1f mm, peak %.1f mm, settled (|e| <= %.2f mm) after %.2f s\n",
                1e3 * Num(e, "initial_error_m"), 1e3 * Num(e, "peak_error_m"), 1e3 * Num(e, "settle_band_m"),
                Num(e, "settle_time_sec"));
    if (e.Has("switch_instant_sec"))
      std::printf("  switch at %.2f s: error before %.1f mm, peak after %.1f mm, settled %.2f s after it\n",
                  Num(e, "switch_instant_sec"), 1e3 * Num(e, "error_at_switch_m"), 1e3 * Num(e, "peak_after_switch_m"),
                  Num(e, "settle_after_switch_sec"));
  }
  if (summary.Has("frames_total"))
    std::printf("  frames: %.0f of %.0f done, %.0f valid, %.0f dropped, %.0f invalid; feature error RMS %.3f px\n",
                Num(summary, "frames_done"), Num(summary, "frames_total"), Num(summary, "frames_valid"),
                Num(summary, "frames_dropped"), Num(summary, "frames_invalid"), Num(summary, "feature_error_rms_px"));
  if (summary.Has("realtime_factor"))
    std::printf("  speed: %.2f s simulated in %.2f s (%.1fx real time); median frame %.0f us, stages sum %.0f us\n",
                Num(summary, "simulated_sec"), Num(summary, "wall_sec"), Num(summary, "realtime_factor"),
                Num(summary, "frame_wall_us"), Num(summary, "stage_sum_median_us"));
  if (summary.Has("bad_messages") || summary.Has("camera"))
    std::printf("  bus: %.0f re-requests, %.0f bad messages (controller), %.0f (camera)\n",
                Num(summary, "frame_retries"), Num(summary, "bad_messages"),
                summary.Has("camera") ? Num(summary["camera"], "bad_messages") : 0.0);
  if (!ok) {
    if (summary.Has("error") && !summary["error"].AsString().empty())
      std::printf("  error: %s\n", summary["error"].AsString().c_str());
    if (summary.Has("camera") && !summary["camera"]["error"].AsString().empty())
      std::printf("  camera: %s\n", summary["camera"]["error"].AsString().c_str());
  }
  if (!plot_note.empty()) std::printf("  plots: %s\n", plot_note.c_str());
  std::string listed;
  for (const char* f : {"errors.csv", "frames.csv", "timing.csv", "summary.json", "camera.mp4", "world.mp4", "errors.png",
                        "errors_steady.png"})
    if (fs::exists(fs::path(out) / f)) listed += std::string(" ") + f;
  std::printf("  outputs in %s/:%s\n", fs::absolute(out).lexically_normal().string().c_str(), listed.c_str());
  if (!lcm_log.empty()) std::printf("  LCM log: %s\n", lcm_log.c_str());
  std::fflush(stdout);
  if (stop.load()) throw RunError("interrupted (SIGINT); files so far are in " + out);
  if (!ok)
    throw RunError(std::string(camera.status != 0 ? "mrvs_camera" : "mrvs_controller") + " failed (exit " +
                   std::to_string(camera.status != 0 ? camera.status : controller.status) + ")");
  return 0;
}

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_run";
  spec.summary = "runs a scenario end to end: camera process + controller process over LCM";
  spec.flags = {{"lcm-url", "URL", "LCM URL for both processes (default: LCM's default)"},
                {"realtime", "", "pace simulated time to the wall clock (default: as fast as possible)"},
                {"lcm-log", "FILE", "record every message in LCM's log format (lcm-logplayer reads it)"}};
  return mrvs::cli::RunApp(spec, argc, argv, Run);
}
