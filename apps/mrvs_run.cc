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
#include "mrvs/common/folder_lock.h"
#include "mrvs/common/launcher.h"
#include "mrvs/common/process.h"
#include "mrvs/control/design.h"
#include "mrvs/io/json.h"
#include "mrvs/io/page_script.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/messaging/log_recorder.h"
#include "mrvs/pipeline/linear_counterpart.h"
#include "mrvs/pipeline/run_figures.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/pipeline/visual_controller.h"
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

// The command from its start to its exit, one method per phase: the plan (the scenario, the flags and the
// folder), the run (its processes and, beside them, what its end needs), the summary that merges what
// they wrote, the figures and the page, and the screen.
class RunCommand {
 public:
  explicit RunCommand(const mrvs::cli::Args& args) : args_(args) {}
  int Execute();

 private:
  bool Plan();  // false: --check or --print-scenario, answered
  void PrepareFolder();
  std::vector<std::string> ControllerArgv() const;
  void StartEndJobs();
  void RunProcesses();
  void MergeSummary();
  void ListFiles();
  void Account();
  void WriteSummary(bool report_failure);
  void DrawFiguresAndPage();
  void PrintScreen() const;
  bool loop_words_wanted() const { return linear_job_.wanted || s_->output.report; }

  const mrvs::cli::Args& args_;
  // The output folder, held from the plan to the exit (and by every process started, which inherits it):
  // declared first, so that it goes last.
  std::optional<mrvs::FolderLock> lock_;
  const Clock::time_point t_start_ = Clock::now();
  std::optional<mrvs::CommandUsage> usage_;
  // The plan.
  std::optional<mrvs::scenario::Scenario> s_;
  std::optional<mrvs::control::ControllerDesign> design_;
  std::string camera_mode_, url_, lcm_log_, out_, bin_, run_id_;
  bool external_ = false, attached_ = false;
  std::vector<std::string> common_;  // the processes' shared arguments
  const std::atomic<bool>* stop_ = nullptr;
  // What the run's end needs but its start does not: the page's Python process (report.py --wait, which
  // imports while the run goes on and writes report.html when told "go" after it) and the exact linear
  // counterpart (only the scenario and the design: a thread of this process, into DIR/linear/). Both wait
  // for the controller's word that the frame loop has begun (its --loop-fd; the end of that socket if it
  // fails before), so that they do not share the cores with the camera's start, which the first frame
  // waits for. Declared in this order: the thread ends (the socket's far end closed) before the page goes.
  std::optional<mrvs::io::EarlyPage> page_;
  std::string page_error_;  // why the page's process could not be made ready
  LinearJob linear_job_;
  FiguresJob figures_;  // joined before the linear counterpart goes
  // Declared after the jobs, so that it goes first: its processes killed and the loop socket ended, the
  // jobs' threads end before they are joined.
  std::optional<mrvs::RunLauncher> launcher_;
  std::optional<mrvs::messaging::LogRecorder> recorder_;
  // The outcome.
  double wall_ = 0;
  std::optional<mrvs::summary::LcmLogFigures> log_figures_;
  mrvs::summary::RunSummary summary_;
  bool ok_ = false;
  std::string failure_;  // "mrvs_controller killed by SIGKILL; mrvs_camera exit 1: ...", the first to end first
  std::string plot_note_, report_note_;
  std::optional<mrvs::io::PageUsage> plot_usage_;  // the page's Python process, once it has run
};

int RunCommand::Execute() {
  using namespace mrvs;
  PreferHugePagesInChildren();    // the camera's start touches thousands of fresh pages
  PrefaultLibrariesInChildren();  // and its libLLVM's relocations thousands more
  usage_.emplace();               // from here: what a shell that exec'd mrvs_run had used is not its
  if (!Plan()) return 0;
  PrepareFolder();
  RunProcesses();
  MergeSummary();
  WriteSummary(/*report_failure=*/true);
  DrawFiguresAndPage();
  WriteSummary(/*report_failure=*/false);  // once more: its files and the resources, the page's included
  PrintScreen();
  if (stop_->load()) throw RunError(std::string(pipeline::StopReason()) + "; files so far are in " + out_);
  if (!ok_) throw RunError(failure_.empty() ? std::string("the run failed") : failure_);
  // The run is whole, but not the record of its messages that was asked for.
  if (log_figures_ && !log_figures_->complete) throw RunError("the LCM log is incomplete: " + log_figures_->Describe());
  // Nor what was asked to show it.
  if (!plot_note_.empty()) throw RunError("the run is complete, its figures are not: " + plot_note_);
  if (!report_note_.empty()) throw RunError("the run is complete, its page is not: " + report_note_);
  return 0;
}

bool RunCommand::Plan() {
  using namespace mrvs;
  const cli::Args& args = args_;
  s_.emplace(apps::LoadScenario(args));
  const scenario::Scenario& s = *s_;
  // The visual controller's design is part of the scenario's validity (a bad design: exit 2, now).
  design_.emplace(pipeline::DesignVisualController(s));
  camera_mode_ = args.Value("camera", "local");
  if (camera_mode_ != "local" && camera_mode_ != "external" && camera_mode_ != "attached")
    throw UserError("--camera " + camera_mode_ + ": must be local, external or attached");
  external_ = camera_mode_ == "external";
  // attached: the camera is a worker that is up already (mrvs_camera worker, told to serve --run-id).
  attached_ = camera_mode_ == "attached";
  if (attached_ != args.Has("run-id"))
    throw UserError(attached_ ? "--camera attached needs the run id its worker serves (--run-id)"
                              : "--run-id goes with --camera attached (otherwise each run makes its own)");
  if (attached_) messaging::CheckRunId(args.Value("run-id"));
  url_ = args.Value("lcm-url");
  messaging::CheckUrl(url_);
  pipeline::CheckLoopPriorityEnvironment();
  lcm_log_ = args.Value("lcm-log");
  if (!lcm_log_.empty()) {  // --check refuses a log that could not be written, too
    const fs::path parent = fs::absolute(lcm_log_).parent_path();
    std::error_code ec;
    if (!fs::is_directory(parent, ec))
      throw UserError("--lcm-log " + lcm_log_ + ": cannot be written: no folder " + parent.string());
    if (fs::is_directory(lcm_log_, ec))
      throw UserError("--lcm-log " + lcm_log_ + ": cannot be written: it is a folder");
    if (::access(parent.c_str(), W_OK) != 0)
      throw UserError("--lcm-log " + lcm_log_ + ": cannot be written: " + std::strerror(errno));
  }
  if (apps::ReportCheck(args, s)) return false;
  out_ = apps::OutputDir(args, s);
  lock_.emplace(FolderLock::Take(out_));  // before anything in it is removed or written
  if (!lcm_log_.empty()) {                // one line now, not a failure once the processes run
    const int fd = ::open(lcm_log_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw UserError("--lcm-log " + lcm_log_ + ": cannot be written: " + std::strerror(errno));
    ::close(fd);
  }
  messaging::CheckMulticastRoute(url_);  // one line here, rather than one from each process
  stop_ = &pipeline::InstallStopSignals();
  bin_ = SelfDir();
  // Its own channels on the bus (messaging/channels.h).
  run_id_ = attached_ ? args.Value("run-id") : messaging::NewRunId();
  common_ = {"--config", args.config, "--out", out_, "--run-id", run_id_, "--quiet"};
  for (const auto& set : args.sets) {
    common_.push_back("--set");
    common_.push_back(set);
  }
  if (!url_.empty()) {
    common_.push_back("--lcm-url");
    common_.push_back(url_);
  }
  linear_job_.wanted = s.output.plots || s.output.linear;
  return true;
}

// Removes what a previous run left, so that no stale file passes for this run's output, and writes the
// resolved scenario.
void RunCommand::PrepareFolder() {
  using namespace mrvs;
  for (const summary::RunFileSpec& f : summary::RunFiles())
    if (f.file != summary::RunFile::kScenario) RemoveEarlier(fs::path(out_) / f.name);
  for (const std::string& f : summary::EarlierRunFiles()) RemoveEarlier(fs::path(out_) / f);
  apps::WriteScenarioFile(out_, args_, *s_);
}

std::vector<std::string> RunCommand::ControllerArgv() const {
  std::vector<std::string> ctl = {bin_ + "/mrvs_controller"};
  ctl.insert(ctl.end(), common_.begin(), common_.end());
  if (loop_words_wanted()) {
    ctl.push_back("--loop-fd");
    ctl.push_back(std::to_string(mrvs::kPassedFd));
  }
  if (args_.Has("realtime")) ctl.push_back("--realtime");
  if (external_ || attached_) {
    ctl.push_back("--camera");
    ctl.push_back(camera_mode_);
  }
  return ctl;
}

// The page's process and the linear counterpart once the loop has begun; the figures once the
// controller's files are written.
void RunCommand::StartEndJobs() {
  using namespace mrvs;
  if (!loop_words_wanted()) return;
  linear_job_.thread = std::thread([this] {
    const scenario::Scenario& s = *s_;
    struct Ended {  // however the thread ends
      LinearJob& job;
      ~Ended() { job.End(); }
    } ended{linear_job_};
    launcher_->NextWord();  // 'L', or the controller's end before it
    try {                   // nothing may leave this thread: the page then runs after the run, or says why it cannot
      if (s.output.report) page_.emplace("report.py", std::vector<std::string>{"run", out_});
    } catch (const std::exception& e) {
      page_error_ = e.what();
    }
    if (!linear_job_.wanted) return;
    const auto t_linear = Clock::now();
    const std::string linear = summary::InRun(out_, summary::RunFile::kLinear);
    try {
      fs::create_directories(linear);
      apps::WriteScenarioFile(linear, args_, s);
      pipeline::LinearCounterpart lin = pipeline::SimulateLinearCounterpart(s, *design_, linear);
      summary::LinearSummary lin_summary = lin.Summary(s, *design_);
      lin_summary.provenance = apps::Provenance(args_, s);
      io::WriteJson(summary::InRun(linear, summary::RunFile::kSummary), lin_summary.ToJson());
      linear_job_.result = std::move(lin);
    } catch (const std::exception& e) {
      linear_job_.error = e.what();
    }
    linear_job_.sec = std::chrono::duration<double>(Clock::now() - t_linear).count();
  });
  if (!s_->output.plots) return;  // (plots imply the linear counterpart)
  figures_.thread = std::thread([this] {
    linear_job_.WaitForEnd();  // the controller's 'L' has been heard by then, and the counterpart is made
    // 'F': a complete run's files are written. Anything else (its end, a stop): drawn after the run if
    // it went well.
    if (launcher_->NextWord() != LoopWord::kFilesWritten || stop_->load() || !linear_job_.error.empty() ||
        !linear_job_.result)
      return;
    try {
      const summary::RunSummary controller_summary =
          summary::RunSummary::Read(summary::InRun(out_, summary::RunFile::kSummary));
      pipeline::DrawRunFigures(out_, linear_job_.result->samples, controller_summary);
      figures_.drawn = true;
    } catch (const std::exception& e) {
      figures_.error = e.what();
    }
  });
}

void RunCommand::RunProcesses() {
  using namespace mrvs;
  const auto t0 = Clock::now();
  launcher_.emplace(/*with_loop_socket=*/loop_words_wanted());
  // Every message of the run's own channels (other runs on the same URL stay out of its log), received by a
  // socket of this process's that is bound and joined before either process starts.
  if (!lcm_log_.empty()) recorder_.emplace(url_, messaging::ChannelsFor(run_id_).prefix, lcm_log_);
  if (!external_ && !attached_) {
    std::vector<std::string> cam = {bin_ + "/mrvs_camera", "serve"};
    cam.insert(cam.end(), common_.begin(), common_.end());
    launcher_->Start("mrvs_camera", cam);
  }
  launcher_->Start("mrvs_controller", ControllerArgv(), /*loop=*/loop_words_wanted());
  StartEndJobs();
  // A failed process leaves the others its peer timeout to notice, and then the time to finish their files.
  launcher_->Wait(s_->pipeline.peer_timeout_sec + grace::kFinishAfterPeerSec, *stop_, &pipeline::StopSignal);
  if (recorder_) {
    // What the processes sent before their end is on this host's socket within microseconds; 50 ms of
    // quiet on the bus is ample for a loaded machine's softirq backlog to reach it.
    const messaging::LogCounts c = recorder_->Finish(0.05, 2.0);
    recorder_.reset();
    summary::LcmLogFigures f;
    f.file = lcm_log_;
    f.messages = c.messages;
    f.messages_by_channel = c.by_channel;
    f.missing = c.missing;
    f.kernel_drops = c.kernel_drops;
    f.receive_buffer_bytes = c.receive_buffer_bytes;
    f.error = c.error;
    f.complete = c.complete();
    log_figures_ = f;
  }
  wall_ = std::chrono::duration<double>(Clock::now() - t0).count();
}

// Merges what the camera reported into the summary, and compares with the exact linear counterpart. A
// controller that died wrote no summary: says here what is known, so that every run leaves one.
void RunCommand::MergeSummary() {
  using namespace mrvs;
  const scenario::Scenario& s = *s_;
  const std::string summary_path = summary::InRun(out_, summary::RunFile::kSummary);
  std::optional<summary::RunSummary> written;
  try {
    if (fs::exists(summary_path)) written = summary::RunSummary::Read(summary_path);
  } catch (const RunError&) {
  }
  ok_ = !stop_->load() && launcher_->ok();
  failure_ = launcher_->Failure();
  const ChildProcess& controller = *launcher_->processes().back();
  if (written) {
    summary_ = *written;
  } else {
    summary_.scenario = s.name;
    summary_.scenario_hash = s.resolved_hash;
    summary_.run_id = run_id_;
    summary_.complete = false;
    summary_.error = controller.ok() ? "the controller wrote no summary"
                                     : "mrvs_controller " + controller.HowEnded() +
                                           (controller.last_line.empty() ? "" : ": " + controller.last_line);
    summary_.frames_done = static_cast<int>(CompleteRows(summary::InRun(out_, summary::RunFile::kFrames)));
  }
  const std::string camera_summary_path = summary::InRun(out_, summary::RunFile::kCameraSummary);
  if (fs::exists(camera_summary_path)) {
    try {
      summary_.camera = summary::CameraSummary::FromJson(io::ReadJson(camera_summary_path));
    } catch (const RunError& e) {
      summary::CameraSummary unreadable;
      unreadable.error = "unreadable " + summary::FileName(summary::RunFile::kCameraSummary) + ": " + e.what();
      summary_.camera = unreadable;
    }
  }
  summary_.run_wall_sec = wall_;
  summary_.provenance = apps::Provenance(args_, s);
  summary_.exit_status.emplace();
  for (const ChildProcess* c : launcher_->processes())
    (*summary_.exit_status)[c->name == "mrvs_camera" ? "camera" : "controller"] = c->status();
  summary_.lcm_log = log_figures_;
  linear_job_.Join();  // the page's process, too, has started by now
  if (ok_ && linear_job_.wanted) {
    if (!linear_job_.error.empty()) {
      plot_note_ = "the exact linear counterpart failed: " + linear_job_.error;
    } else {
      // Its samples' figures, computed as for the run's own (steady_rms_vs_linear compares like with like).
      const pipeline::LinearCounterpart& lin = *linear_job_.result;
      summary_.linear = summary::LinearFigures{
          summary::InRun(summary::InRun(out_, summary::RunFile::kLinear), summary::RunFile::kErrors),
          lin.sampled.steady_rms_m, lin.sampled.steady_max_m};
    }
  } else if (linear_job_.wanted) {
    RemoveEarlier(summary::InRun(out_, summary::RunFile::kLinear));  // a failed run has no counterpart to compare with
  }
}

void RunCommand::ListFiles() {
  summary_.files.emplace();
  for (const mrvs::summary::RunFileSpec& f : mrvs::summary::RunFiles())
    if (!f.folder && (fs::exists(fs::path(out_) / f.name) || f.file == mrvs::summary::RunFile::kSummary))
      summary_.files->push_back(f.name);
}

// What the whole command cost, start to exit: each process as it ended (wait4: with the processes it
// waited for), this one, and all together (this process and every child and grandchild it reaped: the
// page's included).
void RunCommand::Account() {
  using namespace mrvs;
  summary::Resources r;
  for (const ChildProcess* c : launcher_->processes())
    (c->name == "mrvs_camera" ? r.camera : r.controller) = Usage(c->cpu_sec, c->max_rss_kb);
  if (plot_usage_) r.report = Usage(plot_usage_->cpu_sec, plot_usage_->max_rss_kb);
  r.linear_wall_sec = linear_job_.sec;
  r.launcher = Usage(usage_->SelfCpuSec(), usage_->SelfMaxRssKb());
  r.total_cpu_sec = usage_->TotalCpuSec();
  if (attached_ && summary_.camera) {  // not a child: the worker counted this run's share itself
    r.camera = summary::ProcessUsage{summary_.camera->cpu_sec, summary_.camera->peak_rss_mb};
    r.total_cpu_sec += r.camera->cpu_sec;
  }
  summary_.resources = r;
  summary_.command_wall_sec = std::chrono::duration<double>(Clock::now() - t_start_).count();
  // Before, during and after the loop, from the loop's ends on the machine's monotonic clock (which
  // steady_clock is, in this process and the controller's).
  const std::optional<summary::LoopFigures>& l = summary_.loop;
  if (l && l->loop_start_monotonic_sec && l->loop_end_monotonic_sec) {
    summary::CommandPhases p;
    p.before_loop_sec =
        *l->loop_start_monotonic_sec - std::chrono::duration<double>(t_start_.time_since_epoch()).count();
    p.loop_sec = *l->loop_end_monotonic_sec - *l->loop_start_monotonic_sec;
    p.after_loop_sec = *summary_.command_wall_sec - p.before_loop_sec - p.loop_sec;
    summary_.command_phases = p;
  }
}

// summary.json with the files and the resources as they are now. The first time, a summary that cannot be
// written fails the run; the second (after the page) only a summary that is there is rewritten.
void RunCommand::WriteSummary(bool report_failure) {
  using namespace mrvs;
  const std::string summary_path = summary::InRun(out_, summary::RunFile::kSummary);
  if (!plot_note_.empty()) summary_.plot_error = plot_note_;
  ListFiles();
  Account();
  try {
    if (report_failure || fs::exists(summary_path)) io::WriteJson(summary_path, summary_.ToJson());
  } catch (const RunError& e) {
    if (!report_failure) return;
    failure_ += std::string(failure_.empty() ? "" : "; ") + e.what();
    ok_ = false;
  }
}

// The plots, SVG from the run's errors.csv and the linear counterpart's (a few milliseconds: no plotting
// process; drawn as the controller ended), then the page a person opens (every figure, plot and video of
// the folder; also for a failed run, whose page says what failed) by scripts/plot/report.py.
void RunCommand::DrawFiguresAndPage() {
  using namespace mrvs;
  figures_.Join();
  if (ok_ && s_->output.plots && plot_note_.empty() && summary_.linear.has_value()) {
    if (!figures_.error.empty()) {
      plot_note_ = figures_.error;
    } else if (!figures_.drawn) {
      try {
        pipeline::DrawRunFigures(out_, linear_job_.result->samples, summary_);
      } catch (const std::exception& e) {
        plot_note_ = e.what();
      }
    }
  } else if (figures_.drawn) {  // the run failed after the controller's end: it has no figures
    for (const summary::RunFile f : {summary::RunFile::kErrorsFigure, summary::RunFile::kErrorsSteadyFigure}) {
      std::error_code ec;
      fs::remove(summary::InRun(out_, f), ec);
    }
  }
  try {
    if (page_) plot_usage_ = page_->Go();  // one that could not start early runs now, and says why it fails
  } catch (const RunError& e) {
    report_note_ = e.what();
  }
  if (report_note_.empty() && !page_error_.empty())
    report_note_ = summary::FileName(summary::RunFile::kReport) + ": " + page_error_;
  page_.reset();
}

// One screen.
void RunCommand::PrintScreen() const {
  using namespace mrvs;
  fmt::print("mrvs_run: {} ({}), {}\n", s_->name, control::ControllerTypeName(s_->controller.type),
             ok_ ? "complete" : "FAILED");
  summary::RunSummary shown = summary_;
  if (ok_) {  // a run that went well has nothing to say about errors
    shown.error.clear();
    if (shown.camera) shown.camera->error.clear();
  }
  std::fputs(shown.BriefReport().c_str(), stdout);
  if (!plot_note_.empty()) fmt::print("  plots: {}\n", plot_note_);
  if (!report_note_.empty()) fmt::print("  report: {}\n", report_note_);
  std::string listed;
  for (const summary::RunFileSpec& f : summary::RunFiles())
    if (!f.folder && fs::exists(fs::path(out_) / f.name)) listed += " " + f.name;
  fmt::print("  outputs in {}/:{}\n", fs::absolute(out_).lexically_normal().string(), listed);
  const std::string& page_name = summary::FileName(summary::RunFile::kReport);
  if (fs::exists(fs::path(out_) / page_name))
    fmt::print("  open in a browser: file://{}\n", (fs::absolute(out_).lexically_normal() / page_name).string());
  if (log_figures_) fmt::print("  LCM log: {}\n", log_figures_->Describe());
  std::fflush(stdout);
}

int Run(const mrvs::cli::Args& args) { return RunCommand(args).Execute(); }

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
