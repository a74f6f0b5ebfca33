// The frame stepper alone, in this process: what it asks the frame source for, which command acts at each
// arm step, and what a frame without a measurement does. The frame source here is the camera's geometry
// (vision::CameraModel::Project of the target's true position), without rendering.
#include "mrvs/pipeline/frame_stepper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/pipeline/controller_node.h"
#include "mrvs/pipeline/linear_counterpart.h"
#include "mrvs/pipeline/visual_controller.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/scenario/target.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_summary.h"
#include "mrvs/test/test_util.h"

namespace mrvs::pipeline {
namespace {

// Answers every request with the exact pixel of the target (or, for the frames in `drop`, a dropped
// frame), and keeps the requests.
class GeometricSource final : public FrameSource {
 public:
  explicit GeometricSource(const scenario::Scenario& s) : camera_(s.camera), target_(s.target) {}
  mrvs::lcmt_mrvs_feature Capture(const mrvs::lcmt_mrvs_capture_request& req) override {
    requests.push_back(req);
    mrvs::lcmt_mrvs_feature f{};
    f.seq = req.seq;
    const Eigen::Vector2d uv =
        camera_.Project(Eigen::Vector2d(req.p_WC_m[0], req.p_WC_m[1]), req.theta_rad, target_.Position(req.t_sec));
    f.u_true_px = uv.x();
    f.v_true_px = uv.y();
    if (drop.count(static_cast<int>(req.seq))) {
      f.status = mrvs::lcmt_mrvs_feature::STATUS_DROPPED;
      f.reason = "dropped";
    } else {
      f.status = mrvs::lcmt_mrvs_feature::STATUS_VALID;
      f.u_px = uv.x();
      f.v_px = uv.y();
    }
    return f;
  }
  double last_transport_us() const override { return 0; }
  int retries() const override { return 0; }
  long bad_messages() const override { return 0; }

  std::vector<mrvs::lcmt_mrvs_capture_request> requests;
  std::set<int> drop;

 private:
  const vision::CameraModel camera_;
  const scenario::TargetTrajectory target_;
};

// Keeps every arm step it is told of.
class Recorder final : public ArmStepObserver {
 public:
  void BeforeArmStep(const ArmStep& step, const arm::ArmState& arm) override {
    steps.push_back(step);
    arm_t.push_back(arm.t_sec);
  }
  std::vector<ArmStep> steps;
  std::vector<double> arm_t;
};

struct SteppedRun {
  explicit SteppedRun(const std::vector<std::string>& sets)
      : s(scenario::LoadScenario("config/default.yaml", sets)),
        design(DesignVisualController(s)),
        timing(control::RunTiming::Of(s.timing, s.controller.type, s.duration_sec, s.controller.switch_time_sec)),
        source(s),
        stepper(s, design, timing) {}
  scenario::Scenario s;
  control::ControllerDesign design;
  control::RunTiming timing;
  GeometricSource source;
  FrameStepper stepper;
};

TEST(FrameStepper, AsksForEachFrameAtItsInstantAndTheArmsPose) {
  SteppedRun run({"controller.type=multirate_feedback_repetitive"});
  for (int i = 0; i < 6; ++i) {
    const arm::ArmState before = run.stepper.arm().state();
    const FrameRecord& r = run.stepper.Step(i, run.source, nullptr);
    const auto& req = run.source.requests.back();
    EXPECT_EQ(req.seq, i);
    EXPECT_DOUBLE_EQ(req.t_sec, i * run.timing.output_period_sec);
    EXPECT_EQ(req.p_WC_m[0], before.p_WC_m.x());
    EXPECT_EQ(req.p_WC_m[1], before.p_WC_m.y());
    EXPECT_EQ(req.theta_rad, before.theta_rad);
    EXPECT_EQ(req.depth_m, run.s.camera.depth_m);
    EXPECT_EQ(r.at_capture.p_WC_m, before.p_WC_m);
    // The arm ran the frame: its clock is one frame later.
    EXPECT_NEAR(run.stepper.arm().state().t_sec, (i + 1) * run.timing.output_period_sec, 1e-9);
  }
}

TEST(FrameStepper, TheMeasuredErrorIsTheTrueErrorForAnExactFeature) {
  SteppedRun run({"controller.type=multirate_feedback_repetitive"});
  const scenario::TargetTrajectory target(run.s.target);
  for (int i = 0; i < 10; ++i) {
    const FrameRecord& r = run.stepper.Step(i, run.source, nullptr);
    ASSERT_TRUE(r.valid);
    const Eigen::Vector2d e_true = target.Position(r.t_capture_sec) - r.at_capture.p_WC_m;
    // Project and WorkspaceError are inverse maps: equal to rounding (errors of at most ~0.1 m).
    EXPECT_NEAR(r.e_meas.x(), e_true.x(), 1e-12);
    EXPECT_NEAR(r.e_meas.y(), e_true.y(), 1e-12);
  }
}

// Each slot's command acts from its start mu_j Ty (uniform: every Tu = 10 arm steps) to the next; a frame's
// record holds the commands that acted; the observer sees every step before it runs, at t = i Ty + k h.
void ExpectSlotsAct(const std::vector<std::string>& sets) {
  SteppedRun run(sets);
  const int steps = run.timing.steps_per_frame, N = run.stepper.num_inputs();
  ASSERT_EQ(N, 4);
  ASSERT_EQ(steps, 40);
  Recorder rec;
  for (int i = 0; i < 8; ++i) {
    rec.steps.clear();
    rec.arm_t.clear();
    const FrameRecord& r = run.stepper.Step(i, run.source, &rec);
    ASSERT_EQ(static_cast<int>(rec.steps.size()), steps);
    int starts = 0;
    for (int k = 0; k < steps; ++k) {
      const ArmStep& st = rec.steps[static_cast<size_t>(k)];
      EXPECT_EQ(st.frame, i);
      EXPECT_EQ(st.step_in_frame, k);
      EXPECT_NEAR(st.t_sec, i * 0.04 + k * 0.001, 1e-12);
      EXPECT_NEAR(rec.arm_t[static_cast<size_t>(k)], st.t_sec, 1e-9);  // the state before the step
      EXPECT_EQ(st.slot, k / 10) << "frame " << i << " step " << k;
      EXPECT_EQ(st.slot_starts, k % 10 == 0);
      starts += st.slot_starts;
      EXPECT_EQ(st.x_ref, r.inputs.col(st.slot)) << "frame " << i << " step " << k;
    }
    EXPECT_EQ(starts, N);
  }
  EXPECT_EQ(run.stepper.final_input(), run.stepper.Step(8, run.source, nullptr).inputs.col(N - 1));
}

TEST(FrameStepper, EachSlotsCommandActsFromItsStart) {
  ExpectSlotsAct({"controller.type=multirate_feedback_repetitive"});
}

TEST(FrameStepper, EachSlotsCommandActsFromItsStartWithADelay) {
  // Td = 15 ms: the first two slots are decided a frame ahead (pre slots), the others when the measurement
  // arrives within the frame; still each acts for its own Tu.
  ExpectSlotsAct({"controller.type=multirate_feedback_repetitive", "timing.measurement_delay_sec=0.015"});
}

TEST(FrameStepper, ADroppedFrameHasNoMeasurementAndTheLoopGoesOn) {
  SteppedRun run({"controller.type=multirate_feedback_repetitive"});
  run.source.drop = {3};
  for (int i = 0; i < 6; ++i) {
    const FrameRecord& r = run.stepper.Step(i, run.source, nullptr);
    if (i == 3) {
      EXPECT_FALSE(r.valid);
      EXPECT_TRUE(std::isnan(r.e_meas.x()) && std::isnan(r.e_meas.y()));
      EXPECT_TRUE(r.feature.status == mrvs::lcmt_mrvs_feature::STATUS_DROPPED);
    } else {
      EXPECT_TRUE(r.valid) << "frame " << i;
      EXPECT_TRUE(std::isfinite(r.e_meas.x()));
    }
  }
}

TEST(FrameStepper, AMissingMeasurementChangesTheCommandsThatFollow) {
  // The same run with frame 3 dropped: the frames before it are identical, the commands after it are not
  // (the controller ran on its prediction instead of a measurement).
  SteppedRun a({"controller.type=multirate_feedback_repetitive"});
  SteppedRun b({"controller.type=multirate_feedback_repetitive"});
  b.source.drop = {3};
  for (int i = 0; i < 6; ++i) {
    const Eigen::MatrixXd ua = a.stepper.Step(i, a.source, nullptr).inputs;
    const Eigen::MatrixXd ub = b.stepper.Step(i, b.source, nullptr).inputs;
    if (i < 3)
      EXPECT_EQ(ua, ub) << "frame " << i;
    else
      EXPECT_NE(ua, ub) << "frame " << i;
  }
}

}  // namespace
}  // namespace mrvs::pipeline

namespace mrvs::pipeline {
namespace {

// Keeps the true error of every arm step, as the pipeline's errors.csv holds it.
class ErrorTrace final : public ArmStepObserver {
 public:
  explicit ErrorTrace(const scenario::Scenario& s) : target_(s.target) {}
  void BeforeArmStep(const ArmStep& step, const arm::ArmState& arm) override {
    const Eigen::Vector2d e = target_.Position(step.t_sec) - arm.p_WC_m;
    samples.t_sec.push_back(step.t_sec);
    samples.e_x.push_back(e.x());
    samples.e_y.push_back(e.y());
  }
  summary::ErrorSamples samples;

 private:
  const scenario::TargetTrajectory target_;
};

// The closed loop over the whole run with exact features, against the exact linear counterpart of the same
// scenario (plant (26), solved between input changes): steady-state RMS over the last base period.
struct SteadyRms {
  double pipeline, linear;
};
SteadyRms ClosedLoop(const std::vector<std::string>& sets, const std::string& name) {
  SteppedRun run(sets);
  ErrorTrace trace(run.s);
  for (int i = 0; i < run.timing.frames; ++i) run.stepper.Step(i, run.source, &trace);
  const summary::ErrorMetrics m = summary::ComputeErrorMetrics(trace.samples, run.s.controller.base_period_sec, -1);
  const std::string dir = test::FreshDir("_" + name);
  return {m.steady_rms_m, SimulateLinearCounterpart(run.s, run.design, dir).steady_rms_m};
}

// Bounds: the arm is the nonlinear two-link with its disturbance observer, not plant (26), and runs
// between the rejection points a little apart from the linear model: measured 1.36 (Td = 0), 1.48
// (Td = 15 ms), 1.15 (feedforward, Td = 15 ms), 1.0001 (single rate). A command one arm step late in its
// slot, or a pre slot left at its old value, raises the multirate ratios well above 1.6.
TEST(FrameStepper, TheClosedLoopFollowsTheExactLinearModel) {
  for (const auto& [sets, name] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"controller.type=multirate_feedback_repetitive"}, "feedback"},
           {{"controller.type=multirate_feedback_repetitive", "timing.measurement_delay_sec=0.015"}, "feedback_td"},
           {{"controller.type=multirate_feedforward_repetitive", "timing.measurement_delay_sec=0.015"},
            "feedforward_td"}}) {
    const SteadyRms r = ClosedLoop(sets, name);
    EXPECT_LT(r.pipeline / r.linear, 1.6) << name << ": " << r.pipeline << " m vs " << r.linear << " m";
    EXPECT_GT(r.pipeline / r.linear, 0.9) << name;
  }
  // The single-rate controller leaves the intersample ripple, 25 times the multirate one in the linear
  // model; the arm follows its command closely enough that the two agree to 1 %.
  const SteadyRms single = ClosedLoop({"controller.type=single_rate"}, "single_rate");
  EXPECT_NEAR(single.pipeline / single.linear, 1.0, 0.01);
}

// ControllerNode waits for its frames' peer (the camera) once its files are made, then says that the loop
// begins, then asks for the first frame; a wait that fails ends the run before any frame and leaves none of
// the files it made. As the loop ends, after the last frame and before its summary is written, it says so
// (the camera then finishes its own files while the node finishes its own); once its files and summary
// are written, before it lets go of its state, it says that too.
TEST(ControllerNode, WaitsForItsFramesOnceItsFilesAreMadeAndRemovesThemWhenTheWaitFails) {
  namespace fs = std::filesystem;
  const scenario::Scenario s = scenario::LoadScenario("config/default.yaml", {"duration_sec=0.8"});
  const std::vector<std::string> files = {"errors.csv", "frames.csv", "timing.csv", "world.mp4"};
  for (const bool camera_comes : {false, true}) {
    SCOPED_TRACE(camera_comes ? "the camera comes" : "the camera never comes");
    const std::string dir = test::FreshDir("_" + std::to_string(camera_comes));
    GeometricSource source(s);
    std::vector<std::string> events;
    ControllerOptions opt;
    opt.out_dir = dir;
    opt.video = true;
    opt.run_id = "t";
    opt.wait_for_frames = [&] {
      for (const auto& f : files) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f << " made before the wait";
      EXPECT_TRUE(source.requests.empty());
      events.push_back("wait");
      if (!camera_comes) throw RunError("the camera did not start");
    };
    opt.on_loop_start = [&] {
      EXPECT_TRUE(source.requests.empty());
      events.push_back("loop");
    };
    opt.on_loop_end = [&](bool complete, const std::string& error, double t_sec) {
      EXPECT_TRUE(complete) << error;
      EXPECT_DOUBLE_EQ(t_sec, 0.8);
      EXPECT_EQ(static_cast<int>(source.requests.size()), 20);  // 0.8 s at Ty = 40 ms
      EXPECT_FALSE(fs::exists(dir + "/summary.json"));
      events.push_back("end");
      throw RunError("ignored");  // the node goes on
    };
    opt.on_files_written = [&](bool complete) {
      EXPECT_TRUE(complete);
      // Every file closed: the summary whole, the logs' last rows and world.mp4 finalised.
      EXPECT_TRUE(summary::RunSummary::Read(dir + "/summary.json").complete);
      std::ifstream frames(dir + "/frames.csv");
      size_t lines = 0;
      for (std::string line; std::getline(frames, line);) ++lines;
      EXPECT_EQ(lines, 21u);  // the header and 20 frames
      events.push_back("files");
      throw RunError("ignored");
    };
    ControllerNode node(s, opt);
    if (!camera_comes) {
      EXPECT_THROW(
          {
            try {
              node.Run(source);
            } catch (const RunError& e) {
              EXPECT_STREQ(e.what(), "the camera did not start");
              throw;
            }
          },
          RunError);
      EXPECT_EQ(events, std::vector<std::string>{"wait"});
      EXPECT_TRUE(source.requests.empty());
      for (const auto& f : files) EXPECT_FALSE(fs::exists(dir + "/" + f)) << f << " left behind";
    } else {
      const RunResult r = node.Run(source);
      EXPECT_TRUE(r.complete) << r.error;
      EXPECT_EQ(events, (std::vector<std::string>{"wait", "loop", "end", "files"}));
      EXPECT_TRUE(fs::exists(dir + "/summary.json"));
      EXPECT_EQ(static_cast<int>(source.requests.size()), r.frames_total);
      for (const auto& f : files) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
    }
  }
}

}  // namespace
}  // namespace mrvs::pipeline
