// mrvs_camera worker: a camera that stays up between runs, for a pool that runs many (mrvs_sweep run starts
// one per slot). Its parent names each run on standard input, one line each, fields separated by tabs:
//
//   serve <TAB> RUN_ID <TAB> SCENARIO_FILE <TAB> OUT_DIR
//
// and the worker serves that run exactly as `mrvs_camera serve --config SCENARIO_FILE --out OUT_DIR
// --run-id RUN_ID` would (the same frames, bytes and camera.mp4), then answers one line on standard output,
// "done RUN_ID ok" or "done RUN_ID failed: WHY", and waits for the next. The run's controller
// (mrvs_controller --camera attached) writes the run's camera_summary.json from the camera's DONE report.
// What a run does not pay for is the process: its start (the renderer's libraries alone, libLLVM above all,
// cost about 70 ms of CPU per process) and OpenCV's and the bus's set-up. End of input: exit 0. A line that
// is not a request: exit 2 naming it. A run that fails (its scenario unreadable, its controller gone) is
// that run's failure, told to its controller; the worker goes on.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "app_common.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/pipeline/camera_link.h"
#include "mrvs/pipeline/camera_server.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/pipeline/threads.h"
#include "mrvs/render/osmesa_library.h"
#include "mrvs/render/scene_renderer.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/run_folder.h"
#include "subcommand.h"

namespace {

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> f;
  size_t start = 0;
  while (true) {
    const size_t tab = line.find('\t', start);
    f.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) return f;
    start = tab + 1;
  }
}

void Answer(const std::string& line) {
  std::fputs((line + "\n").c_str(), stdout);
  std::fflush(stdout);
}

int RunWorker(const mrvs::cli::Args& args) {
  using namespace mrvs;
  pipeline::RunOpenCvOnCallingThreads();  // first: it opens libraries of its own (TBB's)
  render::StartLoadingOsMesa();           // while the pool starts and sends the first request
  const std::string url = args.Value("lcm-url");
  messaging::CheckUrl(url);
  pipeline::CheckLoopPriorityEnvironment();
  const auto& stop = pipeline::InstallStopSignals();
  std::optional<messaging::Bus> bus_storage;  // made at the first request: a worker told nothing sets up nothing
  // The last run's renderer, reset for the next (its context and programs kept); none after a failure.
  std::unique_ptr<render::SceneRenderer> renderer;
  std::string line;
  while (!stop.load() && std::getline(std::cin, line)) {
    const std::vector<std::string> f = SplitTabs(line);
    if (f.size() != 4 || f[0] != "serve")
      throw UserError("worker: not a request: '" + ShortText(line) +
                      "' (expected serve<TAB>RUN_ID<TAB>SCENARIO_FILE<TAB>OUT_DIR)");
    const std::string& run_id = f[1];
    const std::string& file = f[2];
    const std::string& out = f[3];
    if (!messaging::IsValidRunId(run_id))
      throw UserError("worker: run id '" + ShortText(run_id) + "' is not one (a-z, 0-9)");
    if (!bus_storage) bus_storage.emplace(url);
    messaging::Bus& bus = *bus_storage;
    const double cpu0 = pipeline::ProcessCpuSec();
    pipeline::CameraServeResult r;
    double setup_ms = 0.0;
    try {
      const scenario::Scenario s = scenario::LoadScenario(file);
      std::unique_ptr<pipeline::CameraServer> server;
      const auto t_setup = std::chrono::steady_clock::now();
      try {
        server = std::make_unique<pipeline::CameraServer>(
            s, s.output.video ? mrvs::summary::InRun(out, mrvs::summary::RunFile::kCameraVideo) : "",
            std::move(renderer));
        setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_setup).count();
      } catch (const RunError& e) {
        pipeline::ReportCameraFailure(bus, run_id, e.what());
        throw;
      }
      r = pipeline::ServeCamera(bus, *server, s, run_id, &stop, /*startup_allowance_sec=*/10.0, cpu0);
      if (r.ok) renderer = server->TakeRenderer();
    } catch (const UserError& e) {  // its scenario: that run's failure, told to its controller
      pipeline::ReportCameraFailure(bus, run_id, e.what());
      r.error = e.what();
    } catch (const RunError& e) {
      r.error = e.what();
    }
    bus.CountForeignExcept("");
    Answer("done " + run_id +
           (r.ok ? fmt::format(" ok ({} frames, {:.3f} CPU s, the camera's set-up {:.1f} ms)", r.frames_rendered,
                               r.cpu_sec, setup_ms)
                 : " failed: " + r.error));
  }
  return 0;
}

MRVS_SUBCOMMAND({"worker",
                 "a camera that stays up between runs (mrvs_sweep's pool starts one per slot): serves each run "
                 "its standard input names (serve<TAB>RUN_ID<TAB>SCENARIO_FILE<TAB>OUT_DIR), one at a time, as "
                 "serve --run-id would; no --config",
                 {{"lcm-url", "URL", "LCM URL (default: LCM's default)"}},
                 RunWorker,
                 /*needs_config=*/false});

}  // namespace
