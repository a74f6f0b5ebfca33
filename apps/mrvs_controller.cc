// mrvs_controller: the arm (1 ms) and the multirate visual controller; asks mrvs_camera for each frame
// over LCM (lockstep) and writes errors.csv, frames.csv, timing.csv, summary.json and world.mp4.
// Usually started by mrvs_run; see README.md.
#include <cstdio>

#include "app_common.h"
#include "mrvs/common/error.h"
#include "mrvs/io/json.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/pipeline/controller_node.h"
#include "mrvs/pipeline/lcm_link.h"
#include "mrvs/pipeline/plant_model.h"
#include "mrvs/pipeline/signals.h"

namespace {

int Run(const mrvs::cli::Args& args) {
  using namespace mrvs;
  const auto s = apps::LoadScenario(args);
  // The visual controller's design is part of the scenario's validity (a bad design: exit 2, now).
  pipeline::MakeVisualAxisController(s, 0);
  if (apps::ReportCheck(args, s)) return 0;
  const std::string out = apps::OutputDir(args, s);
  const std::string run_id = args.Value("run-id", s.resolved_hash);
  const auto& stop = pipeline::InstallStopSignals();

  messaging::Bus bus(args.Value("lcm-url"));
  pipeline::LcmFrameSource source(bus, s.pipeline, run_id, &stop);
  pipeline::ControllerOptions opt;
  opt.out_dir = out;
  opt.video = s.output.video;
  opt.realtime = args.Has("realtime");
  opt.run_id = run_id;
  opt.stop_requested = &stop;
  opt.publish_arm_state = [&](const lcmt_mrvs_arm_state& m) { source.Publish(m); };
  pipeline::ControllerNode node(s, opt);

  pipeline::RunResult r;
  try {
    source.WaitForCamera(/*startup_allowance_sec=*/10.0);
    r = node.Run(source);
  } catch (const RunError& e) {
    r.error = e.what();
    io::WriteJson(out + "/summary.json", io::Json::Object()
                                             .Set("scenario", s.name)
                                             .Set("scenario_hash", s.resolved_hash)
                                             .Set("run_id", run_id)
                                             .Set("complete", false)
                                             .Set("error", r.error)
                                             .Set("frames_done", 0));
  }
  source.Stop(!r.complete, r.error, /*wait_sec=*/3.0);
  if (!r.complete) throw RunError(r.error + " (frames " + std::to_string(r.frames_done) + " of " +
                                  std::to_string(r.frames_total) + " logged in " + out + ")");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_controller";
  spec.summary = "the arm and the multirate visual controller (asks mrvs_camera for frames over LCM)";
  spec.flags = {{"lcm-url", "URL", "LCM URL (default: LCM's default)"},
                {"run-id", "ID", "identifies the run on the bus (default: the scenario's hash)"},
                {"realtime", "", "pace simulated time to the wall clock"}};
  return mrvs::cli::RunApp(spec, argc, argv, Run);
}
