// mrvs_bench_stages: each stage of one pipeline frame measured alone, in one process, on the scenario's
// own poses (the exact linear run's camera positions are not needed: the camera follows the target with
// the steady-state offset of a tracking loop, which costs the renderer and extractor the same).
// Prints one JSON object of medians [us] per frame:
//   render, extract, encode (annotate + hand the camera frame to the H.264 encoder and wait until it has
//   taken it: in steady state that is the encoder's time per frame), control (both axes' Step),
//   arm (Ty / arm_period steps), roundtrip (capture request + feature answer over LCM, same process),
//   log (the frame's errors.csv rows and frames.csv row), world_video (draw + encode the top view, as for
//   encode).
//   usage: mrvs_bench_stages --config F [--set k=v]... [--lcm-url URL] (frames: the scenario's)
#include <chrono>
#include <filesystem>

#include <fmt/core.h>

#include "app_common.h"
#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/io/video.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/messaging/messages.h"
#include "mrvs/pipeline/camera_server.h"
#include "mrvs/pipeline/visual_controller.h"
#include "mrvs/pipeline/world_view.h"
#include "mrvs/scenario/target.h"
#include "mrvs/summary/metrics.h"

namespace {

using Clock = std::chrono::steady_clock;
double Us(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

int Run(const mrvs::cli::Args& args) {
  using namespace mrvs;
  const auto s = apps::LoadScenario(args);
  const std::string tmp = (std::filesystem::temp_directory_path() / "mrvs_bench_stages").string();
  std::filesystem::create_directories(tmp);
  const double Ty = s.timing.output_period_sec, h = s.timing.arm_period_sec;
  const int frames = static_cast<int>(std::lround(s.duration_sec / Ty));
  const int steps = static_cast<int>(std::lround(Ty / h));
  scenario::TargetTrajectory target(s.target);

  std::vector<double> render, extract, encode, control, arm_us, roundtrip, log, world;
  {
    pipeline::CameraServer server(s, tmp + "/camera.mp4");
    for (int i = 0; i < frames; ++i) {
      const double t = i * Ty;
      const Eigen::Vector2d p_WO = target.Position(t);
      lcmt_mrvs_capture_request r{};
      r.seq = i;
      r.t_sec = t;
      const Eigen::Vector2d p_WC = p_WO - 0.3 * (p_WO - Eigen::Vector2d(s.target.center_m[0], s.target.center_m[1]));
      r.p_WC_m[0] = p_WC.x();
      r.p_WC_m[1] = p_WC.y();
      r.theta_rad = s.arm.initial_joint_rad[0] + s.arm.initial_joint_rad[1];
      const lcmt_mrvs_feature f = server.Answer(r);
      render.push_back(f.render_time_us);
      extract.push_back(f.extract_time_us);
      const auto te = Clock::now();
      server.EncodeLast();
      server.DrainVideo();  // the encoder's own time for this frame, not only the hand-over
      encode.push_back(Us(te));
    }
  }
  {
    const control::ControllerDesign design = pipeline::DesignVisualController(s);
    auto ax = pipeline::MakeVisualAxisController(s, design, 0);
    auto ay = pipeline::MakeVisualAxisController(s, design, 1);
    arm::ArmSimulator arm(s.arm, h);
    io::CsvWriter errors(tmp + "/errors.csv", {"t_sec", "p_WO_x", "p_WO_y", "p_WC_x", "p_WC_y", "e_x", "e_y", "x_ref_x",
                                               "x_ref_y", "q1_rad", "q2_rad", "tau1_nm", "tau2_nm", "d1", "d2"});
    io::CsvWriter frames_csv(tmp + "/frames.csv", std::vector<std::string>(22, "c"));
    io::VideoWriter wv(tmp + "/world.mp4", 1.0 / Ty,
                       cv::Size(pipeline::WorldView::kWidth, pipeline::WorldView::kHeight));
    pipeline::WorldView view(s);
    for (int i = 0; i < frames; ++i) {
      const double t = i * Ty;
      const Eigen::Vector2d e = target.Position(t) - arm.state().p_WC_m;
      const auto tc = Clock::now();
      const Eigen::VectorXd ux = ax->Step(e.x(), true);
      const Eigen::VectorXd uy = ay->Step(e.y(), true);
      control.push_back(Us(tc));
      const auto ta = Clock::now();
      for (int k = 0; k < steps; ++k) {
        const int slot = std::min<int>(static_cast<int>(ux.size()) - 1, k * static_cast<int>(ux.size()) / steps);
        arm.Step(Eigen::Vector2d(ux[slot], uy[slot]));  // the controllers' commands start at p_WC(0) (Reset)
      }
      arm_us.push_back(Us(ta));
      const auto tl = Clock::now();
      for (int k = 0; k < steps; ++k) {
        const auto& st = arm.state();
        errors.Row({t + k * h, 0.1, 0.2, st.p_WC_m.x(), st.p_WC_m.y(), e.x(), e.y(), 0.3, 0.4, st.q_rad[0], st.q_rad[1],
                    st.tau_nm[0], st.tau_nm[1], st.tau_dist_hat_nm[0], st.tau_dist_hat_nm[1]});
      }
      frames_csv.Row(std::vector<double>(22, t));
      log.push_back(Us(tl));
      const auto tw = Clock::now();
      const auto& st = arm.state();
      wv.Write(view.Draw({t, st.q_rad, st.p_WC_m, target.Position(t), st.theta_rad, true, false}));
      wv.Drain();
      world.push_back(Us(tw));
      for (int k = 0; k < steps; ++k) view.AddError(t + k * h, e.norm());
    }
  }
  {
    // LCM round trip alone: the two messages of one frame, published and received by one process
    // (multicast loops back to the sender), so no other work is in the way.
    messaging::Bus bus(args.Value("lcm-url"));
    const messaging::RunChannels ch = messaging::ChannelsFor(messaging::NewRunId());
    bool got_req = false, got_feat = false;
    bus.Subscribe<lcmt_mrvs_capture_request>(ch.capture, [&](const lcmt_mrvs_capture_request&) { got_req = true; });
    bus.Subscribe<lcmt_mrvs_feature>(ch.feature, [&](const lcmt_mrvs_feature&) { got_feat = true; });
    lcmt_mrvs_capture_request r{};
    lcmt_mrvs_feature f{};
    for (int i = 0; i < frames; ++i) {
      const auto t0 = Clock::now();
      got_req = got_feat = false;
      r.seq = f.seq = i;
      bus.Publish(ch.capture, r);
      while (!got_req) bus.HandleFor(100);
      bus.Publish(ch.feature, f);
      while (!got_feat) bus.HandleFor(100);
      roundtrip.push_back(Us(t0));
    }
  }
  io::Json j = io::Json::object();
  using summary::Median;
  j["frames"] = frames;
  j["render_us"] = Median(render);
  j["extract_us"] = Median(extract);
  j["encode_us"] = Median(encode);
  j["control_us"] = Median(control);
  j["arm_us"] = Median(arm_us);
  j["roundtrip_us"] = Median(roundtrip);
  j["log_us"] = Median(log);
  j["world_video_us"] = Median(world);
  double sum = 0;
  for (const auto& [key, value] : j.items())
    if (key != "frames") sum += value.get<double>();
  j["sum_us"] = sum;
  fmt::print("{}\n", io::DumpJson(j));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_bench_stages";
  spec.summary = "each stage of one pipeline frame measured alone";
  spec.flags = {{"lcm-url", "URL", "LCM URL for the round-trip stage"}};
  return mrvs::cli::RunApp(spec, argc, argv, Run);
}
