// mrvs_run: the product as a user meets it. Loads and validates the scenario, makes the output folder,
// starts mrvs_camera serve and mrvs_controller on the same scenario, LCM URL and a new run id (and
// records their messages with --lcm-log), waits for both (with --camera external only the controller, which finds a
// camera server on the bus), draws the plots beside the exact linear counterpart (computed here),
// prints a one-screen summary, and exits non-zero if either process failed (stopping the other).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/core.h>

#include "app_common.h"
#include "mrvs/common/error.h"
#include "mrvs/common/launcher.h"
#include "mrvs/common/process.h"
#include "mrvs/control/design.h"
#include "mrvs/io/json.h"
#include "mrvs/io/plot.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/messaging/log_recorder.h"
#include "mrvs/pipeline/linear_counterpart.h"
#include "mrvs/pipeline/plant_model.h"
#include "mrvs/pipeline/run_figures.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

std::string SelfDir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw mrvs::RunError("cannot find the mrvs binaries (/proc/self/exe)");
  return p.parent_path().string();
}

// Data rows of a CSV file (its lines after the header that end with a newline): what a process that
// died left of its log.
long CompleteRows(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return 0;
  long lines = 0;
  int c;
  while ((c = std::fgetc(f)) != EOF) lines += c == '\n';
  std::fclose(f);
  return lines > 0 ? lines - 1 : 0;
}

// The exact linear counterpart, computed by a thread beside the run. Joined before it is read, and
// always before it goes (a thread still running at destruction would end the process).
struct LinearJob {
  bool wanted = false;
  std::thread thread;
  std::optional<mrvs::pipeline::LinearCounterpart> result;
  std::string error;  // why it failed ("" if it did not)
  double sec = 0.0;   // its wall time
  // Set as the thread ends (the fields above are final then), for the figures' thread.
  std::mutex mutex;
  std::condition_variable ended_cv;
  bool ended = false;
  void End() {
    const std::lock_guard<std::mutex> lock(mutex);
    ended = true;
    ended_cv.notify_all();
  }
  void WaitForEnd() {
    std::unique_lock<std::mutex> lock(mutex);
    ended_cv.wait(lock, [this] { return ended; });
  }
  void Join() {
    if (thread.joinable()) thread.join();
  }
  ~LinearJob() { Join(); }
};

// The run's two figures, drawn by a thread once the controller says that a complete run's files are
// written (errors.csv and its summary.json; 'F' on its --loop-fd, before it waits for the camera's DONE),
// while the camera finishes camera.mp4. Without that word they are drawn after the run.
struct FiguresJob {
  std::thread thread;
  bool drawn = false;
  std::string error;  // why they could not be drawn
  void Join() {
    if (thread.joinable()) thread.join();
  }
  ~FiguresJob() { Join(); }
};

// Removes what an earlier run left at `path` (a file, or the linear/ folder); RunError naming it if that fails.
void RemoveEarlier(const fs::path& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
  if (ec) throw mrvs::RunError("cannot remove " + path.string() + " of an earlier run: " + ec.message());
}

}  // namespace

mrvs::summary::ProcessUsage Usage(double cpu_sec, long max_rss_kb) {
  return {cpu_sec, static_cast<double>(max_rss_kb) / 1024.0};
}

int Run(const mrvs::cli::Args& args) {
  using namespace mrvs;
  const auto t_start = Clock::now();
  PreferHugePagesInChildren();    // the camera's start touches thousands of fresh pages
  PrefaultLibrariesInChildren();  // and its libLLVM's relocations thousands more
  const CommandUsage usage;       // from here: what a shell that exec'd mrvs_run had used is not its
  const auto s = apps::LoadScenario(args);
  // The visual controller's design is part of the scenario's validity (a bad design: exit 2, now).
  const control::ControllerDesign design = pipeline::DesignVisualController(s);
  const std::string camera_mode = args.Value("camera", "local");
  if (camera_mode != "local" && camera_mode != "external" && camera_mode != "attached")
    throw UserError("--camera " + camera_mode + ": must be local, external or attached");
  const bool external = camera_mode == "external";
  // attached: the camera is a worker that is up already (mrvs_camera worker, told to serve --run-id).
  const bool attached = camera_mode == "attached";
  if (attached != args.Has("run-id"))
    throw UserError(attached ? "--camera attached needs the run id its worker serves (--run-id)"
                             : "--run-id goes with --camera attached (otherwise each run makes its own)");
  if (attached) messaging::CheckRunId(args.Value("run-id"));
  const std::string url = args.Value("lcm-url");
  messaging::CheckUrl(url);
  pipeline::CheckLoopPriorityEnvironment();
  const std::string lcm_log = args.Value("lcm-log");
  if (!lcm_log.empty()) {  // --check refuses a log that could not be written, too
    const fs::path parent = fs::absolute(lcm_log).parent_path();
    std::error_code ec;
    if (!fs::is_directory(parent, ec))
      throw UserError("--lcm-log " + lcm_log + ": cannot be written: no folder " + parent.string());
    if (fs::is_directory(lcm_log, ec)) throw UserError("--lcm-log " + lcm_log + ": cannot be written: it is a folder");
    if (::access(parent.c_str(), W_OK) != 0)
      throw UserError("--lcm-log " + lcm_log + ": cannot be written: " + std::strerror(errno));
  }
  if (apps::ReportCheck(args, s)) return 0;
  const std::string out = apps::OutputDir(args, s);
  if (!lcm_log.empty()) {  // one line now, not a failure once the processes run
    const int fd = ::open(lcm_log.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw UserError("--lcm-log " + lcm_log + ": cannot be written: " + std::strerror(errno));
    ::close(fd);
  }
  messaging::CheckMulticastRoute(url);  // one line here, rather than one from each process
  const auto& stop = pipeline::InstallStopSignals();
  const std::string bin = SelfDir();
  // Its own channels on the bus (messaging/channels.h).
  const std::string run_id = attached ? args.Value("run-id") : messaging::NewRunId();

  std::vector<std::string> common = {"--config", args.config, "--out", out, "--run-id", run_id, "--quiet"};
  for (const auto& set : args.sets) {
    common.push_back("--set");
    common.push_back(set);
  }
  if (!url.empty()) {
    common.push_back("--lcm-url");
    common.push_back(url);
  }
  // Remove what a previous run left, so that no stale file passes for this run's output.
  for (const summary::RunFileSpec& f : summary::RunFiles())
    if (f.file != summary::RunFile::kScenario) RemoveEarlier(fs::path(out) / f.name);
  for (const std::string& f : summary::EarlierRunFiles()) RemoveEarlier(fs::path(out) / f);
  apps::WriteScenarioFile(out, args, s);

  // What the run's end needs but its start does not: the page's Python process (report.py --wait, which
  // imports while the run goes on and writes report.html when told "go" after it) and the exact linear
  // counterpart (only the scenario and the design: a thread of this process, into DIR/linear/). Both wait
  // for the controller's word that the frame loop has begun (its --loop-fd; the end of that socket if it
  // fails before), so that they do not share the cores with the camera's start, which the first frame
  // waits for. Declared in this order: the thread ends (the socket's far end closed) before the page goes.
  std::optional<io::EarlyPlot> page;
  std::string page_error;  // why the page's process could not be made ready
  LinearJob linear_job;
  linear_job.wanted = s.output.plots || s.output.linear;
  const bool figures_wanted = s.output.plots;  // (plots imply the linear counterpart)
  FiguresJob figures;                          // joined before the linear counterpart goes

  const auto t0 = Clock::now();
  // Declared after the jobs, so that it goes first: its processes killed and the loop socket ended, the
  // jobs' threads end before they are joined.
  RunLauncher launcher(/*with_loop_socket=*/linear_job.wanted || s.output.report);
  // Every message of the run's own channels (other runs on the same URL stay out of its log), received by a
  // socket of this process's that is bound and joined before either process starts.
  std::optional<messaging::LogRecorder> recorder;
  if (!lcm_log.empty()) recorder.emplace(url, messaging::ChannelsFor(run_id).prefix, lcm_log);
  std::vector<std::string> cam = {bin + "/mrvs_camera", "serve"};
  cam.insert(cam.end(), common.begin(), common.end());
  std::vector<std::string> ctl = {bin + "/mrvs_controller"};
  ctl.insert(ctl.end(), common.begin(), common.end());
  if (linear_job.wanted || s.output.report) {
    ctl.push_back("--loop-fd");
    ctl.push_back(std::to_string(kPassedFd));
  }
  if (args.Has("realtime")) ctl.push_back("--realtime");
  if (external || attached) {
    ctl.push_back("--camera");
    ctl.push_back(camera_mode);
  }
  if (!external && !attached) launcher.Start("mrvs_camera", cam);
  const ChildProcess& controller =
      launcher.Start("mrvs_controller", ctl, /*loop=*/linear_job.wanted || s.output.report);

  if (linear_job.wanted || s.output.report) {
    linear_job.thread = std::thread([&] {
      struct Ended {  // however the thread ends
        LinearJob& job;
        ~Ended() { job.End(); }
      } ended{linear_job};
      launcher.NextWord();  // 'L', or the controller's end before it
      try {                 // nothing may leave this thread: the page then runs after the run, or says why it cannot
        if (s.output.report) page.emplace("report.py", std::vector<std::string>{"run", out});
      } catch (const std::exception& e) {
        page_error = e.what();
      }
      if (!linear_job.wanted) return;
      const auto t_linear = Clock::now();
      const std::string linear = summary::InRun(out, summary::RunFile::kLinear);
      try {
        fs::create_directories(linear);
        apps::WriteScenarioFile(linear, args, s);
        pipeline::LinearCounterpart lin = pipeline::SimulateLinearCounterpart(s, design, linear);
        io::Json lin_summary = lin.ToJson(s, design);
        lin_summary["provenance"] = apps::Provenance(args, s);
        io::WriteJson(summary::InRun(linear, summary::RunFile::kSummary), lin_summary);
        linear_job.result = std::move(lin);
      } catch (const std::exception& e) {
        linear_job.error = e.what();
      }
      linear_job.sec = std::chrono::duration<double>(Clock::now() - t_linear).count();
    });
    if (figures_wanted) {
      figures.thread = std::thread([&] {
        linear_job.WaitForEnd();  // the controller's 'L' has been heard by then, and the counterpart is made
        // 'F': a complete run's files are written. Anything else (its end, a stop): drawn after the run if
        // it went well.
        if (launcher.NextWord() != LoopWord::kFilesWritten || stop.load() || !linear_job.error.empty() ||
            !linear_job.result)
          return;
        try {
          const summary::RunSummary controller_summary =
              summary::RunSummary::Read(summary::InRun(out, summary::RunFile::kSummary));
          pipeline::DrawRunFigures(out, linear_job.result->samples, controller_summary);
          figures.drawn = true;
        } catch (const std::exception& e) {
          figures.error = e.what();
        }
      });
    }
  }
  // A failed process leaves the others its peer timeout to notice, and then the time to finish their files.
  launcher.Wait(s.pipeline.peer_timeout_sec + grace::kFinishAfterPeerSec, stop, &pipeline::StopSignal);
  std::optional<summary::LcmLogFigures> log_figures;
  if (recorder) {
    // What the processes sent before their end is on this host's socket within microseconds; 50 ms of
    // quiet on the bus is ample for a loaded machine's softirq backlog to reach it.
    const messaging::LogCounts c = recorder->Finish(0.05, 2.0);
    recorder.reset();
    summary::LcmLogFigures f;
    f.file = lcm_log;
    f.messages = c.messages;
    f.messages_by_channel = c.by_channel;
    f.missing = c.missing;
    f.kernel_drops = c.kernel_drops;
    f.receive_buffer_bytes = c.receive_buffer_bytes;
    f.error = c.error;
    f.complete = c.complete();
    log_figures = f;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();

  // Merge what the camera reported into the summary, and compare with the exact linear counterpart. A
  // controller that died wrote no summary: say here what is known, so that every run leaves one.
  const std::string summary_path = summary::InRun(out, summary::RunFile::kSummary);
  std::optional<summary::RunSummary> written;
  try {
    if (fs::exists(summary_path)) written = summary::RunSummary::Read(summary_path);
  } catch (const RunError&) {
  }
  bool ok = !stop.load() && launcher.ok();
  std::string failure = launcher.Failure();  // "mrvs_controller killed by SIGKILL; mrvs_camera exit 1: ..."
  summary::RunSummary summary;
  if (written) {
    summary = *written;
  } else {
    summary.scenario = s.name;
    summary.scenario_hash = s.resolved_hash;
    summary.run_id = run_id;
    summary.complete = false;
    summary.error = controller.ok() ? "the controller wrote no summary"
                                    : "mrvs_controller " + controller.HowEnded() +
                                          (controller.last_line.empty() ? "" : ": " + controller.last_line);
    summary.frames_done = static_cast<int>(CompleteRows(summary::InRun(out, summary::RunFile::kFrames)));
  }
  const std::string camera_summary_path = summary::InRun(out, summary::RunFile::kCameraSummary);
  if (fs::exists(camera_summary_path)) {
    try {
      summary.camera = summary::CameraReport::FromJson(io::ReadJson(camera_summary_path));
    } catch (const RunError& e) {
      summary::CameraReport unreadable;
      unreadable.error = "unreadable " + summary::FileName(summary::RunFile::kCameraSummary) + ": " + e.what();
      unreadable.json = io::Json{{"error", unreadable.error}};
      summary.camera = unreadable;
    }
  }
  summary.run_wall_sec = wall;
  summary.provenance = apps::Provenance(args, s);
  summary.exit_status.emplace();
  for (const ChildProcess* c : launcher.processes())
    (*summary.exit_status)[c->name == "mrvs_camera" ? "camera" : "controller"] = c->status();
  summary.lcm_log = log_figures;
  std::string plot_note;
  linear_job.Join();  // the page's process, too, has started by now
  if (ok && linear_job.wanted) {
    if (!linear_job.error.empty()) {
      plot_note = "the exact linear counterpart failed: " + linear_job.error;
    } else {
      // Its samples' figures, computed as for the run's own (steady_rms_vs_linear compares like with like).
      const pipeline::LinearCounterpart& lin = *linear_job.result;
      summary.linear = summary::LinearFigures{
          summary::InRun(summary::InRun(out, summary::RunFile::kLinear), summary::RunFile::kErrors),
          lin.sampled.steady_rms_m, lin.sampled.steady_max_m};
    }
  } else if (linear_job.wanted) {
    RemoveEarlier(summary::InRun(out, summary::RunFile::kLinear));  // a failed run has no counterpart to compare with
  }
  auto list_files = [&] {
    summary.files.emplace();
    for (const summary::RunFileSpec& f : summary::RunFiles())
      if (!f.folder && (fs::exists(fs::path(out) / f.name) || f.file == summary::RunFile::kSummary))
        summary.files->push_back(f.name);
  };
  list_files();
  // What the whole command cost, start to exit: each process as it ended (wait4: with the processes it
  // waited for), this one, and all together (this process and every child and grandchild it reaped: the
  // page's included).
  std::optional<io::PlotUsage> plot_usage;  // the page's Python process, once it has run
  auto resources = [&] {
    summary::Resources r;
    for (const ChildProcess* c : launcher.processes())
      (c->name == "mrvs_camera" ? r.camera : r.controller) = Usage(c->cpu_sec, c->max_rss_kb);
    if (plot_usage) r.report = Usage(plot_usage->cpu_sec, plot_usage->max_rss_kb);
    r.linear_wall_sec = linear_job.sec;
    r.launcher = Usage(usage.SelfCpuSec(), usage.SelfMaxRssKb());
    r.total_cpu_sec = usage.TotalCpuSec();
    if (attached && summary.camera) {  // not a child: the worker counted this run's share itself
      const io::Json& cam = summary.camera->json;
      if (cam.contains("cpu_sec") && cam["cpu_sec"].is_number() && cam.contains("peak_rss_mb")) {
        r.camera = summary::ProcessUsage{cam["cpu_sec"].get<double>(), cam["peak_rss_mb"].get<double>()};
        r.total_cpu_sec += r.camera->cpu_sec;
      }
    }
    summary.resources = r;
    summary.command_wall_sec = std::chrono::duration<double>(Clock::now() - t_start).count();
    // Before, during and after the loop, from the loop's ends on the machine's monotonic clock (which
    // steady_clock is, in this process and the controller's).
    const std::optional<summary::LoopFigures>& l = summary.loop;
    if (l && l->loop_start_monotonic_sec && l->loop_end_monotonic_sec) {
      summary::CommandPhases p;
      p.before_loop_sec =
          *l->loop_start_monotonic_sec - std::chrono::duration<double>(t_start.time_since_epoch()).count();
      p.loop_sec = *l->loop_end_monotonic_sec - *l->loop_start_monotonic_sec;
      p.after_loop_sec = *summary.command_wall_sec - p.before_loop_sec - p.loop_sec;
      summary.command_phases = p;
    }
  };
  resources();
  try {
    io::WriteJson(summary_path, summary.ToJson());
  } catch (const RunError& e) {
    failure += std::string(failure.empty() ? "" : "; ") + e.what();
    ok = false;
  }
  // The plots, SVG from the run's errors.csv and the linear counterpart's (a few milliseconds: no plotting
  // process; drawn above as the controller ended), then the page a person opens (every figure, plot and
  // video of the folder; also for a failed run, whose page says what failed) by scripts/plot/report.py,
  // which needs no plotting library. Then the summary once more: its files and the resources, the page's
  // included.
  std::string report_note;
  figures.Join();
  if (ok && s.output.plots && plot_note.empty() && summary.linear.has_value()) {
    if (!figures.error.empty()) {
      plot_note = figures.error;
    } else if (!figures.drawn) {
      try {
        pipeline::DrawRunFigures(out, linear_job.result->samples, summary);
      } catch (const std::exception& e) {
        plot_note = e.what();
      }
    }
  } else if (figures.drawn) {  // the run failed after the controller's end: it has no figures
    for (const summary::RunFile f : {summary::RunFile::kErrorsFigure, summary::RunFile::kErrorsSteadyFigure}) {
      std::error_code ec;
      fs::remove(summary::InRun(out, f), ec);
    }
  }
  try {
    if (page) plot_usage = page->Go();  // one that could not start early runs now, and says why it fails
  } catch (const RunError& e) {
    report_note = e.what();
  }
  if (report_note.empty() && !page_error.empty())
    report_note = summary::FileName(summary::RunFile::kReport) + ": " + page_error;
  page.reset();
  if (!plot_note.empty()) summary.plot_error = plot_note;
  list_files();
  resources();
  try {
    if (fs::exists(summary_path)) io::WriteJson(summary_path, summary.ToJson());
  } catch (const RunError&) {
  }

  // One screen.
  fmt::print("mrvs_run: {} ({}), {}\n", s.name, control::ControllerTypeName(s.controller.type),
             ok ? "complete" : "FAILED");
  summary::RunSummary shown = summary;
  if (ok) {  // a run that went well has nothing to say about errors
    shown.error.clear();
    if (shown.camera) shown.camera->error.clear();
  }
  std::fputs(shown.BriefReport().c_str(), stdout);
  if (!plot_note.empty()) fmt::print("  plots: {}\n", plot_note);
  if (!report_note.empty()) fmt::print("  report: {}\n", report_note);
  std::string listed;
  for (const summary::RunFileSpec& f : summary::RunFiles())
    if (!f.folder && fs::exists(fs::path(out) / f.name)) listed += " " + f.name;
  fmt::print("  outputs in {}/:{}\n", fs::absolute(out).lexically_normal().string(), listed);
  const std::string& page_name = summary::FileName(summary::RunFile::kReport);
  if (fs::exists(fs::path(out) / page_name))
    fmt::print("  open in a browser: file://{}\n", (fs::absolute(out).lexically_normal() / page_name).string());
  if (log_figures) fmt::print("  LCM log: {}\n", log_figures->Describe());
  std::fflush(stdout);
  if (stop.load()) throw RunError(std::string(pipeline::StopReason()) + "; files so far are in " + out);
  if (!ok) throw RunError(failure.empty() ? std::string("the run failed") : failure);
  // The run is whole, but not the record of its messages that was asked for.
  if (log_figures && !log_figures->complete) throw RunError("the LCM log is incomplete: " + log_figures->Describe());
  return 0;
}

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_run";
  spec.summary = "runs a scenario end to end: camera process + controller process over LCM";
  spec.flags = {
      {"lcm-url", "URL", "LCM URL for both processes (default: LCM's default)"},
      {"camera", "local|external|attached",
       "external: start only the controller, which finds a camera server on the bus (mrvs_camera serve "
       "--config F, on this host or another); attached: start only the controller, whose camera is a "
       "worker that is up already (--run-id); default local"},
      {"run-id", "ID",
       "with --camera attached: the run id that its camera worker (mrvs_camera worker, as mrvs_sweep starts "
       "them) was told to serve"},
      {"realtime", "", "pace simulated time to the wall clock (default: as fast as possible)"},
      {"lcm-log", "FILE",
       "record every message of the run in LCM's log format (lcm-logplayer reads it); exit 1 if any was lost"}};
  return mrvs::cli::RunApp(spec, argc, argv, Run);
}
