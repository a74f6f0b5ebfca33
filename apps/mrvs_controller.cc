// mrvs_controller: the arm (1 ms) and the multirate visual controller; asks mrvs_camera for each frame
// over LCM (lockstep) and writes errors.csv, frames.csv, timing.csv, summary.json and world.mp4.
// With --run-id (as mrvs_run starts it) the camera is the one started for that run; with --camera
// external, or without --run-id, it finds a camera server on the bus (mrvs_camera serve without
// --run-id, on this host or another) whose camera-relevant scenario matches. See README.md.
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include <fmt/core.h>

#include "app_common.h"
#include "mrvs/common/error.h"
#include "mrvs/common/launcher.h"
#include "mrvs/io/json.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/pipeline/controller_node.h"
#include "mrvs/pipeline/lcm_link.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/pipeline/threads.h"
#include "mrvs/pipeline/visual_controller.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"

namespace {

// --loop-fd's descriptor, made close-on-exec (nothing this process starts inherits it).
int LoopFd(const std::string& v) {
  char* end = nullptr;
  const long fd = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || fd < 3 || fd > 1023 || ::fcntl(static_cast<int>(fd), F_GETFD) < 0)
    throw mrvs::UserError("--loop-fd " + v + ": not an open file descriptor above 2");
  ::fcntl(static_cast<int>(fd), F_SETFD, FD_CLOEXEC);
  return static_cast<int>(fd);
}

// The camera's own summary, as it reported it in DONE (a server's files stay on its host), with the
// camera's id when it runs elsewhere.
// camera_summary.json from the text of the camera's DONE (with the id of a camera found on the bus).
mrvs::summary::CameraSummary CameraSummary(const std::string& report, const std::string& camera_id) {
  mrvs::summary::CameraSummary cam;
  try {
    cam = mrvs::summary::CameraSummary::FromJson(mrvs::io::ParseJson(report));
  } catch (const mrvs::RunError& e) {
    cam = {};
    cam.error = std::string("unreadable camera report: ") + e.what();
  }
  if (!camera_id.empty()) cam.camera_id = camera_id;
  return cam;
}

int Run(const mrvs::cli::Args& args) {
  using namespace mrvs;
  const auto s = apps::LoadScenario(args);
  // The visual controller's design is part of the scenario's validity (a bad design: exit 2, now).
  const control::ControllerDesign design = pipeline::DesignVisualController(s);
  const std::string camera = args.Value("camera", args.Has("run-id") ? "local" : "external");
  if (camera != "local" && camera != "external" && camera != "attached")
    throw UserError("--camera " + camera + ": must be local, external or attached");
  if (camera == "attached" && !args.Has("run-id")) throw UserError("--camera attached needs the run's --run-id");
  const std::string url = args.Value("lcm-url");
  messaging::CheckUrl(url);
  pipeline::CheckLoopPriorityEnvironment();
  const std::string run_id = args.Has("run-id") ? args.Value("run-id") : messaging::NewRunId();
  messaging::CheckRunId(run_id);
  // --loop-fd: 'L' as the loop begins (mrvs_run starts the page's process and the linear counterpart then,
  // so that they do not share the cores with the camera's start), 'F' once a complete run's files and
  // summary.json are written (mrvs_run draws the figures then, while the camera finishes camera.mp4), then
  // closed.
  int loop_fd = args.Has("loop-fd") ? LoopFd(args.Value("loop-fd")) : -1;
  if (apps::ReportCheck(args, s)) return 0;
  const std::string out = apps::OutputDir(args, s);
  if (!args.Has("quiet")) apps::WriteScenarioFile(out, args, s);  // started by hand (mrvs_run writes its own)
  pipeline::RunOpenCvOnCallingThreads();
  const auto& stop = pipeline::InstallStopSignals();
  const bool external = camera == "external";
  // Whose camera_summary.json: a camera of this run writes its own; one that serves other runs too (a
  // camera server, or a pool's worker) reports it in DONE and this process writes it.
  const bool camera_reports = external || camera == "attached";

  messaging::Bus bus(url);
  pipeline::LcmFrameSource source(bus, s, run_id, &stop);
  pipeline::ControllerOptions opt;
  opt.out_dir = out;
  opt.video = s.output.video;
  opt.realtime = args.Has("realtime");
  if (isatty(STDOUT_FILENO)) opt.progress = stdout;  // on a terminal only: logs and pipes get nothing extra
  opt.run_id = run_id;
  opt.stop_requested = &stop;
  opt.design = &design;  // designed once, above
  opt.publish_arm_state = [&](const lcmt_mrvs_arm_state& m) { source.Publish(m); };
  opt.publish_input = [&](const lcmt_mrvs_input& m) { source.Publish(m); };
  const auto tell_launcher = [&loop_fd](char byte) {
    if (loop_fd < 0) return;
    // A socket: no SIGPIPE if the launcher is gone. Anything else (a pipe given by hand): write.
    if (::send(loop_fd, &byte, 1, MSG_NOSIGNAL) < 0 && errno == ENOTSOCK) {
      [[maybe_unused]] const ssize_t w = ::write(loop_fd, &byte, 1);
    }
  };
  opt.on_loop_start = [&tell_launcher] { tell_launcher('L'); };
  opt.on_files_written = [&tell_launcher](bool complete) {
    if (complete) tell_launcher('F');
  };
  // The camera finishes camera.mp4 while this process finishes world.mp4 and its logs (source.Stop below
  // tells it again and waits for its DONE).
  opt.on_loop_end = [&source](bool complete, const std::string& error, double t_sec) {
    source.TellStop(!complete, error, t_sec);
  };
  // The camera is waited for once the node's files are made (ControllerNode::Run).
  opt.wait_for_frames = [&source, external] {
    if (external)
      source.FindCamera(/*startup_allowance_sec=*/0.0);
    else
      source.WaitForCamera(/*startup_allowance_sec=*/10.0);
  };
  pipeline::ControllerNode node(s, opt);

  pipeline::RunResult r;
  try {
    if (external) {
      if (!args.Has("run-id"))
        fmt::print("mrvs_controller: run {}: looking for a camera (mrvs_camera serve) on {}\n", run_id, bus.url_text());
    } else if (!args.Has("quiet")) {
      fmt::print("mrvs_controller: run {0}: waiting for its camera (mrvs_camera serve --run-id {0}) on {1}\n", run_id,
                 bus.url_text());
    }
    std::fflush(stdout);
    r = node.Run(source);
  } catch (const RunError& e) {
    r.error = e.what();
    try {  // a summary if it can still be written; the cause above is what gets reported
      summary::RunSummary failed;
      failed.scenario = s.name;
      failed.scenario_hash = s.resolved_hash;
      failed.run_id = run_id;
      failed.error = r.error;
      io::WriteJson(summary::InRun(out, summary::RunFile::kSummary), failed.ToJson());
    } catch (const RunError&) {
    }
  }
  if (loop_fd >= 0) {  // its 'F' went as the files were written; the camera's DONE is waited for below
    ::close(loop_fd);
    loop_fd = -1;
  }
  source.Stop(!r.complete, r.error, r.frames_done * s.timing.output_period_sec, grace::kCameraDoneSec);
  if (camera_reports && !source.camera_report().empty()) {
    try {
      io::WriteJson(summary::InRun(out, summary::RunFile::kCameraSummary),
                    CameraSummary(source.camera_report(), external ? source.camera_id() : "").ToJson());
    } catch (const RunError&) {
      if (r.complete) throw;  // otherwise the run's own failure is the one to report
    }
  }
  if (!r.complete && r.frames_total == 0) throw RunError(r.error);  // before the first frame
  if (!r.complete)
    throw RunError(fmt::format("{} (frames {} of {} logged in {})", r.error, r.frames_done, r.frames_total, out));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_controller";
  spec.summary = "the arm and the multirate visual controller (asks mrvs_camera for frames over LCM)";
  spec.flags = {{"lcm-url", "URL", "LCM URL (default: LCM's default)"},
                {"run-id", "ID", "the run's id on the bus (a-z, 0-9); its camera was started with the same id"},
                {"camera", "local|external|attached",
                 "external: find a camera server on the bus (mrvs_camera serve without --run-id); the default "
                 "without --run-id. attached: the run's camera is a worker that serves other runs too "
                 "(mrvs_camera worker); its summary comes in its DONE"},
                {"realtime", "", "pace simulated time to the wall clock"},
                {"loop-fd", "FD",
                 "write L to this open descriptor as the frame loop begins, F once a complete run's files are "
                 "written, then close it (mrvs_run passes it)"},
                {"quiet", "", "no start line (mrvs_run, which starts it, prints its own)"}};
  return mrvs::cli::RunApp(spec, argc, argv, Run);
}
