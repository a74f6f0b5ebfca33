// RunSummary: summary.json written from its fields and read back into them, the parts a failed run
// leaves out, one clear error for a value of the wrong kind, and the console report made from the fields.
#include "mrvs/summary/run_summary.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <map>

#include "mrvs/common/error.h"
#include "mrvs/summary/compare_summary.h"
#include "mrvs/test/test_util.h"

namespace mrvs::summary {
namespace {

using test::RunErrorOf;
using ::testing::HasSubstr;
using ::testing::Not;

RunSummary Full() {
  RunSummary s;
  s.scenario = "default";
  s.scenario_hash = "0123abcd";
  s.run_id = "abc123";
  s.complete = true;
  s.frames_done = 250;
  LoopFigures& l = s.loop.emplace();
  l.scenario_file = "config/default.yaml";
  l.controller = "multirate_feedforward_repetitive";
  l.timing = {0.04, 0.01, 0.001, 0.0123, 4, 2, {0.0, 0.25, 0.5, 0.75}, 1.0};
  l.frames_total = 250;
  l.frames_valid = 247;
  l.frames_dropped = 2;
  l.frames_invalid = 1;
  l.feature_error_rms_px = 0.0112;
  l.feature_error_max_px = 0.031;
  l.measurement_error_rms_m = 3.3e-6;
  l.design = SummaryDesign{0.71, 1.5e-3, 13};
  ErrorMetrics e;
  e.steady_rms_m = 5.4e-5;
  e.steady_max_m = 1.13e-4;
  e.initial_error_m = 0.0;
  e.peak_error_m = 0.0807;
  e.settle_band_m = 1e-3;
  e.settle_time_sec = 0.95;
  e.switch_instant_sec = 0.52;
  e.error_at_switch_m = 0.0807;
  e.peak_after_switch_m = 0.0802;
  e.settle_after_switch_sec = 0.43;
  l.errors = e;
  l.simulated_sec = 10.0;
  l.wall_sec = 1.25;
  l.loop_start_monotonic_sec = 1000.25;
  l.loop_end_monotonic_sec = 1001.5;
  l.realtime_paced = true;
  l.realtime_lateness_us = Lateness{10000, 12.0, 150.0, 900.0};
  l.realtime_scheduling = "SCHED_FIFO priority 10";
  l.loop_scheduling = "SCHED_FIFO priority 10";
  l.stage_median_us = {2000, 300, 400, 20, 300, 500, 100, 600};
  l.frame_wall_us = 5000;
  l.frame_retries = 3;
  l.bad_messages = 2;
  l.bad_messages_by_channel = {{"MRVS_abc123_FEATURE", 2}};
  l.foreign_messages = 7;
  l.unsound_answers = 1;
  l.unsound_frames = 0;
  l.arm_torque_saturated_steps = 5;
  l.arm_near_singular_steps = 0;
  s.camera.emplace();
  s.camera->ok = true;
  s.camera->bad_messages = 4;
  s.camera->foreign_messages = 6;
  s.run_wall_sec = 1.5;
  s.provenance = io::Json{{"version", "1.0"}};
  s.exit_status = std::map<std::string, int>{{"camera", 0}, {"controller", 0}};
  s.linear = LinearFigures{"out/linear/errors.csv", 1.0e-5, 2.0e-5};
  s.files = std::vector<std::string>{"scenario.yaml", "errors.csv", "summary.json"};
  Resources r;
  r.camera = ProcessUsage{1.2, 80};
  r.controller = ProcessUsage{0.6, 58};
  r.report = ProcessUsage{1.0, 90};
  r.launcher = ProcessUsage{0.2, 30};
  r.linear_wall_sec = 0.05;
  r.total_cpu_sec = 4.4;
  s.resources = r;
  s.command_wall_sec = 2.5;
  s.command_phases = CommandPhases{0.75, 1.25, 0.5};
  return s;
}

TEST(RunSummary, WritesAndReadsBackEveryField) {
  const RunSummary s = Full();
  const io::Json j = s.ToJson();
  const std::string text = io::DumpJson(j, 2);
  // Through text, as a run folder holds it.
  const RunSummary back = RunSummary::FromJson(io::ParseJson(text));
  EXPECT_EQ(io::DumpJson(back.ToJson(), 2), text);
  ASSERT_TRUE(back.loop && back.loop->errors && back.loop->design && back.loop->realtime_lateness_us);
  EXPECT_EQ(back.loop->frames_valid, 247);
  EXPECT_EQ(back.loop->realtime_scheduling, "SCHED_FIFO priority 10");
  EXPECT_EQ(back.loop->loop_scheduling, "SCHED_FIFO priority 10");
  EXPECT_EQ(back.loop->timing.nu, (std::vector<double>{0.0, 0.25, 0.5, 0.75}));
  EXPECT_EQ(back.loop->errors->settle_after_switch_sec, 0.43);
  EXPECT_EQ(back.loop->stage_median_us[static_cast<size_t>(Stage::kRoundtrip)], 500);
  EXPECT_EQ(back.loop->bad_messages_by_channel.at("MRVS_abc123_FEATURE"), 2);
  EXPECT_EQ(back.camera->bad_messages, 4);
  EXPECT_EQ(back.resources->report->peak_rss_mb, 90);
  EXPECT_EQ(back.files, s.files);
  EXPECT_EQ(back.loop->loop_end_monotonic_sec, 1001.5);
  ASSERT_TRUE(back.command_phases);
  EXPECT_EQ(back.command_phases->after_loop_sec, 0.5);
}

TEST(RunSummary, DerivedFiguresAreComputedFromTheFields) {
  const io::Json j = Full().ToJson();
  EXPECT_DOUBLE_EQ(j.at("realtime_factor").get<double>(), 10.0 / 1.25);
  EXPECT_DOUBLE_EQ(j.at("stage_sum_median_us").get<double>(), 2000 + 300 + 400 + 20 + 300 + 500 + 100 + 600);
  EXPECT_DOUBLE_EQ(j.at("steady_rms_vs_linear").get<double>(), 5.4e-5 / 1.0e-5);
  ASSERT_EQ(j.at("stage_median_us").size(), static_cast<size_t>(kStageCount));
  EXPECT_EQ(std::next(j.at("stage_median_us").begin(), 5).key(), "roundtrip_us");
  EXPECT_TRUE(j.at("frames_valid").is_number_integer()) << "counts are written as integers";
}

TEST(RunSummary, ARunThatNeverReachedTheLoopWritesOnlyWhatIsKnown) {
  RunSummary s;
  s.scenario = "default";
  s.scenario_hash = "h";
  s.run_id = "r";
  s.error = "no camera answered";
  const io::Json j = s.ToJson();
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  EXPECT_EQ(keys,
            (std::vector<std::string>{"scenario", "scenario_hash", "run_id", "complete", "error", "frames_done"}));
  const RunSummary back = RunSummary::FromJson(j);
  EXPECT_FALSE(back.complete);
  EXPECT_FALSE(back.loop.has_value());
  EXPECT_EQ(back.error, "no camera answered");
  EXPECT_TRUE(std::isnan(back.steady_rms_vs_linear()));
}

// A period the document lacks is not a period of 0 (mrvs_compare refuses such a run).
TEST(RunSummary, ATimingPeriodLeftOutReadsAsNaN) {
  io::Json j = Full().ToJson();
  j.at("timing").erase("measurement_delay_sec");
  const RunSummary back = RunSummary::FromJson(j);
  EXPECT_TRUE(std::isnan(back.loop->timing.measurement_delay_sec));
  EXPECT_EQ(back.loop->timing.output_period_sec, 0.04);
}

TEST(RunSummary, ANonFiniteFigureIsNullAndReadsBackAsNaN) {
  RunSummary s = Full();
  s.linear->steady_rms_m = 0.0;  // a ratio over zero
  s.loop->errors->steady_rms_m = 0.0;
  const io::Json j = io::ParseJson(io::DumpJson(s.ToJson()));  // as the file holds it
  EXPECT_TRUE(j.at("steady_rms_vs_linear").is_null());
  s.loop->feature_error_rms_px = std::nan("");
  const RunSummary back = RunSummary::FromJson(io::ParseJson(io::DumpJson(s.ToJson())));
  EXPECT_TRUE(std::isnan(back.loop->feature_error_rms_px));
}

TEST(RunSummary, AValueOfTheWrongKindNamesItsKey) {
  io::Json j = Full().ToJson();
  j["errors"]["steady_rms_m"] = "small";
  try {
    RunSummary::FromJson(j);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_THAT(e.what(), HasSubstr("errors.steady_rms_m: not a number"));
  }
  io::Json k = Full().ToJson();
  k["frames_valid"] = 2.5;
  EXPECT_THROW(
      {
        try {
          RunSummary::FromJson(k);
        } catch (const RunError& e) {
          EXPECT_THAT(e.what(), HasSubstr("frames_valid: not a whole number"));
          throw;
        }
      },
      RunError);
  EXPECT_THROW(RunSummary::FromJson(io::ParseJson("[1, 2]")), RunError);
}

TEST(RunSummary, TheBriefReportShowsTheFieldsInTheirUnits) {
  const std::string b = Full().BriefReport();
  EXPECT_THAT(b, HasSubstr("steady-state error (last 1 s): RMS 0.054 mm, max 0.113 mm"));
  EXPECT_THAT(b, HasSubstr("(exact linear model: RMS 0.010 mm)"));
  EXPECT_THAT(b, HasSubstr("transient: initial 0.0 mm, peak 80.7 mm, settled (|e| <= 1.00 mm) after 0.95 s"));
  EXPECT_THAT(b, HasSubstr("switch at 0.52 s: error before 80.7 mm, peak after 80.2 mm, settled 0.43 s after it"));
  EXPECT_THAT(b, HasSubstr("frames: 250 of 250 done, 247 valid, 2 dropped, 1 invalid; feature error RMS 0.011 px"));
  EXPECT_THAT(b, HasSubstr("speed: 10.00 s simulated in 1.25 s (8.0x real time); median frame 5000 us, stages sum "
                           "4220 us"));
  EXPECT_THAT(b,
              HasSubstr("pacing: each arm step started after its wall-clock time by p50 12 us, p99 150 us, max 900 us "
                        "(SCHED_FIFO priority 10)\n"));
  EXPECT_THAT(
      b,
      HasSubstr("whole command: 2.50 s (4.0x real time): 0.75 s before the loop, 0.50 s after it, 4.40 CPU seconds"));
  EXPECT_THAT(b, HasSubstr("bus: run abc123, 3 re-requests; bad messages 2 (controller), 4 (camera); foreign "
                           "messages 7 (controller), 6 (camera)"));
  EXPECT_THAT(b, Not(HasSubstr("error:")));
  EXPECT_EQ(b.back(), '\n');
}

TEST(RunSummary, TheBriefReportLeavesOutWhatARunDidNotHave) {
  RunSummary s = Full();
  s.loop->errors->switch_instant_sec = -1;  // no switch (not the feedforward controller)
  s.loop->realtime_lateness_us.reset();
  s.linear.reset();
  s.complete = false;
  s.error = "the camera stopped answering";
  const std::string b = s.BriefReport();
  EXPECT_THAT(b, Not(HasSubstr("switch at")));
  EXPECT_THAT(b, Not(HasSubstr("pacing:")));
  EXPECT_THAT(b, Not(HasSubstr("exact linear model")));
  EXPECT_THAT(b, HasSubstr("  error: the camera stopped answering\n"));
}

// A count that no int holds is refused, not wrapped (1e30 frames would read as -2147483648).
TEST(RunSummary, ACountOutsideItsTypeIsNotAWholeNumber) {
  for (const io::Json& v : {io::Json(1e30), io::Json(-1e30), io::Json(int64_t{1} << 40), io::Json(uint64_t{1} << 63)}) {
    io::Json j = Full().ToJson();
    j["frames_valid"] = v;
    EXPECT_EQ(RunErrorOf([&] { RunSummary::FromJson(j); }), "summary.json: frames_valid: not a whole number")
        << io::DumpJson(v);
  }
  io::Json j = Full().ToJson();
  j["frame_retries"] = int64_t{1} << 40;  // an int64_t field holds it
  EXPECT_EQ(RunSummary::FromJson(j).loop->frame_retries, int64_t{1} << 40);
}

CameraSummary ACamera() {
  CameraSummary c;
  c.ok = true;
  c.run_id = "abc123";
  c.frames_rendered = 250;
  c.requests = 251;
  c.repeated_requests = 1;
  c.bad_messages = 2;
  c.bad_messages_by_channel = {{"MRVS_abc123_CAPTURE", 2}};
  c.foreign_messages = 3;
  c.cpu_sec = 0.75;
  c.peak_rss_mb = 80.5;
  c.scheduling = "SCHED_OTHER";
  return c;
}

TEST(CameraSummary, WritesItsKeysInOrderAndReadsThemBack) {
  CameraSummary c = ACamera();
  io::Json j = c.ToJson();
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"ok", "error", "run_id", "frames_rendered", "requests", "repeated_requests",
                                            "unsound_requests", "bad_messages", "bad_messages_by_channel",
                                            "foreign_messages", "cpu_sec", "peak_rss_mb", "scheduling"}))
      << "camera_id only for a camera found on the bus";
  c.camera_id = "host:42";
  const std::string text = io::DumpJson(c.ToJson());  // as the DONE message carries it
  const CameraSummary back = CameraSummary::FromJson(io::ParseJson(text));
  EXPECT_EQ(io::DumpJson(back.ToJson()), text);
  EXPECT_EQ(back.camera_id, "host:42");
  EXPECT_EQ(back.bad_messages_by_channel.at("MRVS_abc123_CAPTURE"), 2);
  EXPECT_EQ(back.peak_rss_mb, 80.5);
}

TEST(CameraSummary, IsSummaryJsonsCameraAndAWrongKindNamesTheFile) {
  RunSummary s = Full();
  s.camera = ACamera();
  const io::Json j = s.ToJson();
  EXPECT_EQ(j.at("camera"), ACamera().ToJson());
  EXPECT_EQ(RunSummary::FromJson(j).camera->frames_rendered, 250);
  io::Json bad = ACamera().ToJson();
  bad["requests"] = "many";
  EXPECT_EQ(RunErrorOf([&] { CameraSummary::FromJson(bad); }), "camera_summary.json: requests: not a whole number");
  EXPECT_EQ(RunErrorOf([&] { CameraSummary::FromJson(io::Json::array()); }),
            "camera_summary.json: the document: not an object");
}

TEST(LinearSummary, WritesEveryFieldAndReadsItBack) {
  LinearSummary l;
  l.scenario = "default";
  l.scenario_file = "config/default.yaml";
  l.scenario_hash = "f0a1";
  l.controller = "multirate_feedforward_repetitive";
  l.timing = Full().loop->timing;
  l.initial_p_WC_m = {0.285, 0.402};
  l.missing_frames = {7, 9};
  l.errors.steady_window_sec = {9.0, 10.0};
  l.errors.steady_rms_m = 1.0e-5;
  l.errors.steady_max_at_rejection_points_m = 4e-10;
  l.errors.switch_instant_sec = 0.52;
  l.provenance = io::Json{{"mrvs_version", "0.1.0"}};
  const std::string text = io::DumpJson(l.ToJson(), 2);
  const LinearSummary back = LinearSummary::FromJson(io::ParseJson(text));
  EXPECT_EQ(io::DumpJson(back.ToJson(), 2), text);
  EXPECT_EQ(back.missing_frames, (std::vector<int>{7, 9}));
  EXPECT_EQ(back.errors.switch_instant_sec, 0.52);
  EXPECT_EQ(back.timing.nu, l.timing.nu);
  EXPECT_EQ(back.kind, "exact linear model (mrvs_analyze simulate)");
  l.errors.switch_instant_sec.reset();  // not the feedforward controller: no key
  EXPECT_FALSE(l.ToJson().at("errors").contains("switch_instant_sec"));
  io::Json bad = l.ToJson();
  bad["missing_frames"] = io::Json::array({1, "two"});
  EXPECT_EQ(RunErrorOf([&] { LinearSummary::FromJson(bad); }), "summary.json: missing_frames[1]: not a whole number");
}

TEST(CompareSummary, WritesTheRunsTimingAndMetricsAndReadsThemBack) {
  CompareSummary c;
  c.name = "a vs b";
  c.runs = {{"a", "/runs/a", "default", "single_rate", "h1", true},
            {"b", "/runs/b", "default", "multirate", "h2", false}};
  c.timing = {0.04, 0.01, 0.001, 0.0, 0.0, 10.0, std::nan("")};
  c.metrics["steady_rms_m"] = io::Json{{"a", 2.5e-4}, {"b", nullptr}};
  c.metrics["frames_valid"] = io::Json{{"a", 250}, {"b", 249}};
  const io::Json j = io::ParseJson(io::DumpJson(c.ToJson()));
  EXPECT_TRUE(j.at("timing").at("steady_window_sec").is_null()) << "no base period: null, not 0";
  EXPECT_EQ(std::next(j.at("metrics").begin(), 1).key(), "frames_valid") << "the metrics keep their order";
  EXPECT_FALSE(j.contains("plot_error"));
  const CompareSummary back = CompareSummary::FromJson(j);
  EXPECT_EQ(back.runs.at(1).controller, "multirate");
  EXPECT_FALSE(back.runs.at(1).complete);
  EXPECT_TRUE(std::isnan(back.timing.steady_window_sec));
  EXPECT_EQ(back.metrics, c.metrics);
  io::Json bad = j;
  bad["runs"][1]["complete"] = "yes";
  EXPECT_EQ(RunErrorOf([&] { CompareSummary::FromJson(bad); }), "compare.json: runs[1].complete: not true or false");
}

TEST(Lateness, NearestRankPercentiles) {
  std::vector<float> l;
  for (int i = 100; i >= 1; --i) l.push_back(static_cast<float>(i));  // 1 .. 100 us, in any order
  const Lateness t = Lateness::Of(l);
  EXPECT_EQ(t.steps, 100);
  EXPECT_EQ(t.p50, 50);  // the 50th of 100
  EXPECT_EQ(t.p99, 99);
  EXPECT_EQ(t.max, 100);
}

}  // namespace
}  // namespace mrvs::summary
