// mrvs_camera serve: answers mrvs_controller's capture requests over LCM: renders the frame, extracts the
// feature, answers; writes camera.mp4 and camera_summary.json.
#include <cstdio>

#include "app_common.h"
#include "mrvs/common/error.h"
#include "mrvs/io/json.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/pipeline/camera_server.h"
#include "mrvs/pipeline/lcm_link.h"
#include "mrvs/pipeline/signals.h"
#include "subcommand.h"

namespace {

int RunServe(const mrvs::cli::Args& args) {
  using namespace mrvs;
  const auto s = apps::LoadScenario(args);
  const std::string out = apps::OutputDir(args, s);
  const std::string run_id = args.Value("run-id", s.resolved_hash);
  const auto& stop = pipeline::InstallStopSignals();
  messaging::Bus bus(args.Value("lcm-url"));
  pipeline::CameraServer server(s, s.output.video ? out + "/camera.mp4" : "");
  const pipeline::CameraServeResult r =
      pipeline::ServeCamera(bus, server, s.pipeline, run_id, &stop, /*startup_allowance_sec=*/10.0);
  io::WriteJson(out + "/camera_summary.json", io::Json::Object()
                                                  .Set("ok", r.ok)
                                                  .Set("error", r.error)
                                                  .Set("frames_rendered", r.frames)
                                                  .Set("requests", r.requests)
                                                  .Set("repeated_requests", r.repeated_requests)
                                                  .Set("bad_messages", r.bad_messages));
  if (!r.ok) throw RunError(r.error);
  return 0;
}

MRVS_SUBCOMMAND({"serve",
                 "answer the controller's capture requests over LCM; writes camera.mp4",
                 {{"lcm-url", "URL", "LCM URL (default: LCM's default)"},
                  {"run-id", "ID", "identifies the run on the bus (default: the scenario's hash)"}},
                 RunServe});

}  // namespace
