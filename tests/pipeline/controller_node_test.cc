// ControllerNode without a bus: its frames come from a CameraServer in this process (the real renderer and
// feature extractor), answering each request as the camera process would. What the node writes, the order
// of its callbacks, and how it ends when the frames' source fails, a stop is asked for, or its peer never
// comes.
#include "mrvs/pipeline/controller_node.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/control/run_timing.h"
#include "mrvs/io/csv.h"
#include "mrvs/pipeline/camera_server.h"
#include "mrvs/pipeline/frame_source.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"
#include "mrvs/test/test_util.h"

namespace mrvs::pipeline {
namespace {

namespace fs = std::filesystem;

// The camera's answers, in this process; `on_capture(seq)` runs before each (it may throw, as a dead peer
// makes LcmFrameSource::Capture throw).
class InProcessCamera : public FrameSource {
 public:
  explicit InProcessCamera(const scenario::Scenario& s) : server_(s, "") {}
  mrvs::lcmt_mrvs_feature Capture(const mrvs::lcmt_mrvs_capture_request& request) override {
    if (on_capture) on_capture(request.seq);
    ++captures;
    return server_.Answer(request);
  }
  double last_transport_us() const override { return 0.0; }
  int retries() const override { return 0; }
  long bad_messages() const override { return 0; }

  std::function<void(int64_t seq)> on_capture;
  int captures = 0;

 private:
  CameraServer server_;
};

class ControllerNodeTest : public test::ScratchDirTest {
 protected:
  ControllerNodeTest() : test::ScratchDirTest("controller_node") {}

  // One second of the default scenario (25 frames), without world.mp4.
  static scenario::Scenario Short() {
    return scenario::LoadScenario("config/default.yaml", {"duration_sec=1.0", "output.video=false"});
  }
  ControllerOptions Options(const std::string& sub) {
    ControllerOptions o;
    o.out_dir = (dir() / sub).string();
    fs::create_directories(o.out_dir);
    o.video = false;
    o.run_id = "r" + sub;
    o.wait_for_frames = [this] { calls.push_back("wait_for_frames"); };
    o.on_loop_start = [this] { calls.push_back("on_loop_start"); };
    o.on_loop_end = [this](bool complete, const std::string&, double) {
      calls.push_back(complete ? "on_loop_end complete" : "on_loop_end incomplete");
    };
    o.on_files_written = [this](bool complete) {
      calls.push_back(complete ? "on_files_written complete" : "on_files_written incomplete");
    };
    return o;
  }
  static size_t Rows(const std::string& csv) { return io::ReadCsv(csv).rows.size(); }

  std::vector<std::string> calls;
};

TEST_F(ControllerNodeTest, ARunWritesEveryFileAndCallsBackInOrder) {
  const scenario::Scenario s = Short();
  const control::RunTiming t =
      control::RunTiming::Of(s.timing, s.controller.type, s.duration_sec, s.controller.switch_time_sec);
  InProcessCamera camera(s);
  ControllerOptions o = Options("run");
  const std::string out = o.out_dir;
  ControllerNode node(s, std::move(o));
  const RunResult r = node.Run(camera);
  EXPECT_TRUE(r.complete) << r.error;
  EXPECT_EQ(r.frames_done, t.frames);
  EXPECT_EQ(r.frames_total, t.frames);
  EXPECT_EQ(camera.captures, t.frames);  // one request per frame: nothing lost in this process
  EXPECT_EQ(calls, (std::vector<std::string>{"wait_for_frames", "on_loop_start", "on_loop_end complete",
                                             "on_files_written complete"}));
  using summary::InRun;
  using summary::RunFile;
  EXPECT_EQ(Rows(InRun(out, RunFile::kErrors)), static_cast<size_t>(t.steps) + 1);  // t = 0 .. duration
  EXPECT_EQ(Rows(InRun(out, RunFile::kFrames)), static_cast<size_t>(t.frames));
  EXPECT_EQ(Rows(InRun(out, RunFile::kTiming)), static_cast<size_t>(t.frames));
  EXPECT_EQ(io::ReadCsv(InRun(out, RunFile::kFrames)).columns, summary::Columns(RunFile::kFrames, t.N));
  EXPECT_FALSE(fs::exists(InRun(out, RunFile::kWorldVideo)));
  const summary::RunSummary sum = summary::RunSummary::Read(InRun(out, RunFile::kSummary));
  EXPECT_TRUE(sum.complete);
  EXPECT_EQ(sum.run_id, "rrun");
  ASSERT_TRUE(sum.loop && sum.loop->errors);
  EXPECT_EQ(sum.loop->frames_valid, t.frames) << "the default target stays in the image";
  EXPECT_EQ(sum.loop->timing.N, t.N);
  EXPECT_EQ(sum.loop->timing.M, t.M);
  EXPECT_EQ(sum.loop->timing.nu, t.nu);
  EXPECT_EQ(sum.loop->errors->switch_instant_sec, t.switch_instant_sec);
  // The summary's figures are those of the errors.csv it wrote (ComputeErrorMetrics on its samples).
  const summary::ErrorMetrics again = summary::ComputeErrorMetrics(
      summary::ReadErrorSamples(InRun(out, RunFile::kErrors)), s.controller.base_period_sec, t.switch_instant_sec);
  EXPECT_EQ(sum.loop->errors->steady_rms_m, again.steady_rms_m);
  EXPECT_EQ(sum.loop->errors->peak_error_m, again.peak_error_m);
}

// The lockstep makes a run a function of its scenario: the same files, whatever the timing of the answers.
TEST_F(ControllerNodeTest, TheSameScenarioGivesTheSameFiles) {
  const scenario::Scenario s = Short();
  std::vector<std::string> outs;
  for (const char* sub : {"a", "b"}) {
    InProcessCamera camera(s);
    ControllerOptions o = Options(sub);
    outs.push_back(o.out_dir);
    ControllerNode(s, std::move(o)).Run(camera);
  }
  for (const summary::RunFile f : {summary::RunFile::kErrors, summary::RunFile::kFrames})
    EXPECT_EQ(test::ReadFile(summary::InRun(outs[0], f)), test::ReadFile(summary::InRun(outs[1], f)))
        << summary::FileName(f);
}

TEST_F(ControllerNodeTest, ASourceThatFailsEndsTheRunWithItsReasonAndKeepsWhatWasLogged) {
  const scenario::Scenario s = Short();
  InProcessCamera camera(s);
  camera.on_capture = [](int64_t seq) {
    if (seq == 10) throw RunError("the camera stopped answering");
  };
  ControllerOptions o = Options("failed");
  const std::string out = o.out_dir;
  const RunResult r = ControllerNode(s, std::move(o)).Run(camera);
  EXPECT_FALSE(r.complete);
  EXPECT_NE(r.error.find("the camera stopped answering"), std::string::npos) << r.error;
  EXPECT_EQ(r.frames_done, 10);
  EXPECT_EQ(Rows(summary::InRun(out, summary::RunFile::kFrames)), 10u) << "every frame before the failure, whole";
  EXPECT_EQ(calls.back(), "on_files_written incomplete");
  const summary::RunSummary sum = summary::RunSummary::Read(summary::InRun(out, summary::RunFile::kSummary));
  EXPECT_FALSE(sum.complete);
  EXPECT_EQ(sum.frames_done, 10);
  EXPECT_NE(sum.error.find("the camera stopped answering"), std::string::npos) << sum.error;
}

TEST_F(ControllerNodeTest, AStopEndsTheRunAtTheNextFrame) {
  const scenario::Scenario s = Short();
  InProcessCamera camera(s);
  std::atomic<bool> stop{false};
  camera.on_capture = [&stop](int64_t seq) {
    if (seq == 5) stop = true;  // as SIGINT would, while frame 5 is on its way
  };
  ControllerOptions o = Options("stopped");
  o.stop_requested = &stop;
  const RunResult r = ControllerNode(s, std::move(o)).Run(camera);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.frames_done, 6) << "frame 5 is finished, no frame after it starts";
  EXPECT_EQ(camera.captures, 6);
}

// A run in which the camera never saw the target is no success, whatever its error looks like: incomplete,
// with the reason, and no feature error where nothing was measured.
TEST_F(ControllerNodeTest, ARunThatNeverSawTheTargetIsNotComplete) {
  const scenario::Scenario s = scenario::LoadScenario(
      "config/default.yaml", {"duration_sec=1.0", "output.video=false", "camera.light_gain=0.05"});
  InProcessCamera camera(s);
  ControllerOptions o = Options("dark");
  const std::string out = o.out_dir;
  const RunResult r = ControllerNode(s, std::move(o)).Run(camera);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.frames_done, 25) << "every frame ran";
  EXPECT_NE(r.error.find("the camera saw the target in none of the 25 frames"), std::string::npos) << r.error;
  const summary::RunSummary sum = summary::RunSummary::Read(summary::InRun(out, summary::RunFile::kSummary));
  EXPECT_FALSE(sum.complete);
  EXPECT_EQ(sum.error, r.error);
  ASSERT_TRUE(sum.loop);
  EXPECT_EQ(sum.loop->frames_valid, 0);
  EXPECT_TRUE(std::isnan(sum.loop->feature_error_rms_px)) << "nothing was measured";
  EXPECT_TRUE(std::isnan(sum.loop->measurement_error_rms_m));
  EXPECT_EQ(Rows(summary::InRun(out, summary::RunFile::kFrames)), 25u) << "its files are whole all the same";
  EXPECT_EQ(calls.back(), "on_files_written incomplete");
}

// A peer that never comes: Run throws its error before the first frame, and leaves no files of a run
// behind.
TEST_F(ControllerNodeTest, APeerThatNeverComesFailsBeforeAnyFrame) {
  const scenario::Scenario s = Short();
  InProcessCamera camera(s);
  ControllerOptions o = Options("no_peer");
  const std::string out = o.out_dir;
  o.wait_for_frames = [] { throw RunError("no camera answered within 10 s"); };
  ControllerNode node(s, std::move(o));
  EXPECT_EQ(test::RunErrorOf([&] { node.Run(camera); }), "no camera answered within 10 s");
  EXPECT_EQ(camera.captures, 0);
  EXPECT_TRUE(calls.empty()) << calls.front();
  for (const summary::RunFile f : {summary::RunFile::kErrors, summary::RunFile::kFrames, summary::RunFile::kTiming})
    EXPECT_FALSE(fs::exists(summary::InRun(out, f))) << summary::FileName(f);
}

}  // namespace
}  // namespace mrvs::pipeline
