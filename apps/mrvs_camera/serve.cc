// mrvs_camera serve: the camera's process. With --run-id (as mrvs_run starts it) it serves that one run:
// renders each requested frame, extracts the feature, answers; writes camera.mp4 and camera_summary.json
// into --out. Without --run-id it is a camera server for controllers on other hosts (mrvs_run --camera
// external): it waits for them on the bus, serves one run at a time into DIR/<run id>/ and stays up for
// the next (--once: exits after one run).
#include <cstdio>
#include <memory>
#include <string>
#include <system_error>

#include <fmt/core.h>

#include "app_common.h"
#include "mrvs/common/error.h"
#include "mrvs/io/json.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/pipeline/camera_link.h"
#include "mrvs/pipeline/camera_server.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/pipeline/threads.h"
#include "mrvs/render/osmesa_library.h"
#include "mrvs/summary/run_folder.h"
#include "subcommand.h"

namespace {

int RunServe(const mrvs::cli::Args& args) {
  using namespace mrvs;
  // OpenCV's first, which opens libraries of its own (TBB's), then libOSMesa's load beside the scenario, the
  // bus and the server's set-up (a dlopen waits for another's end).
  pipeline::RunOpenCvOnCallingThreads();
  render::StartLoadingOsMesa();
  const auto s = apps::LoadScenario(args);
  const std::string url = args.Value("lcm-url");
  messaging::CheckUrl(url);
  pipeline::CheckLoopPriorityEnvironment();
  const auto& stop = pipeline::InstallStopSignals();
  if (!args.Has("run-id")) {                                                  // a camera server
    const std::string out = args.out ? *args.out : s.output.dir + "/camera";  // runs go to out/<run id>/
    messaging::Bus bus(url);
    auto log = [](const std::string& line) {
      try {  // a log line that cannot be written (its reader gone) is dropped: the server goes on serving
        fmt::print("mrvs_camera: {}\n", line);
        std::fflush(stdout);
      } catch (const std::system_error&) {
      }
    };
    const pipeline::CameraServeResult r = pipeline::ServeCameras(bus, s, out, args.Has("once"), &stop, log);
    if (stop.load()) log(std::string(pipeline::StopReason()) + ": stopped");
    if (!r.ok) throw RunError(r.error);
    return 0;
  }
  const std::string run_id = args.Value("run-id");
  messaging::CheckRunId(run_id);
  const std::string out = apps::OutputDir(args, s);
  messaging::Bus bus(url);
  std::unique_ptr<pipeline::CameraServer> server;
  try {
    server = std::make_unique<pipeline::CameraServer>(
        s, s.output.video ? summary::InRun(out, summary::RunFile::kCameraVideo) : "");
  } catch (const RunError& e) {  // tell the controller at once rather than let it wait for READY
    pipeline::ReportCameraFailure(bus, run_id, e.what());
    throw;
  }
  if (!args.Has("quiet")) {
    fmt::print(
        "mrvs_camera: run {0}: serving scenario {1} on {2} into {3}/; waiting for its controller "
        "(mrvs_controller --run-id {0})\n",
        run_id, s.name, bus.url_text(), out);
    std::fflush(stdout);
  }
  const pipeline::CameraServeResult r =
      pipeline::ServeCamera(bus, *server, s, run_id, &stop, /*startup_allowance_sec=*/10.0);
  server.reset();
  try {
    io::WriteJson(summary::InRun(out, summary::RunFile::kCameraSummary), r.ToJson());
  } catch (const RunError&) {
    if (r.ok) throw;  // otherwise the run's own failure is the one to report
  }
  if (!r.ok) throw RunError(r.error);
  return 0;
}

MRVS_SUBCOMMAND({"serve",
                 "answer capture requests over LCM and write camera.mp4: for the run --run-id (as mrvs_run "
                 "starts it), or, without it, for controllers elsewhere on the bus (mrvs_run --camera external), "
                 "one run at a time into DIR/<run id>/",
                 {{"lcm-url", "URL", "LCM URL (default: LCM's default)"},
                  {"run-id", "ID", "serve only this run (a-z, 0-9; mrvs_run passes it)"},
                  {"once", "", "without --run-id: exit after one run"},
                  {"quiet", "", "with --run-id: no start line (mrvs_run, which starts it, prints its own)"}},
                 RunServe});

}  // namespace
