// A finished point's figures read from its summary (NaN where the summary has none), and whether a point's
// summary says it is done.
#include "mrvs/experiment/sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "mrvs/io/json.h"
#include "mrvs/summary/run_summary.h"
#include "mrvs/test/test_util.h"

namespace mrvs::experiment {
namespace {

summary::RunSummary Finished() {
  summary::RunSummary s;
  s.scenario = "default";
  s.scenario_hash = "0123abcd";
  s.complete = true;
  s.frames_done = 250;
  summary::LoopFigures& l = s.loop.emplace();
  l.frames_total = 250;
  l.frames_valid = 240;
  l.frames_dropped = 6;
  l.frames_invalid = 4;
  l.feature_error_rms_px = 0.21;
  summary::ErrorMetrics e;
  e.steady_rms_m = 1.5e-5;
  e.steady_max_m = 3.0e-5;
  e.settle_time_sec = 2.25;
  l.errors = e;
  l.simulated_sec = 10;
  l.wall_sec = 4;
  s.run_wall_sec = 4.5;
  s.exit_status = std::map<std::string, int>{{"camera", 0}, {"controller", 0}};
  s.linear = summary::LinearFigures{"linear/errors.csv", 1.0e-5, 2.0e-5};
  return s;
}

std::map<std::string, double> Collect(const summary::RunSummary& s) {
  const PointMetrics m = CollectPoint(SweepSpec{}, SweepPoint{}, s);
  return {m.values.begin(), m.values.end()};
}

TEST(CollectPoint, TheFiguresOfTheSummaryInTheColumnsOfSweepCsv) {
  const auto m = Collect(Finished());
  EXPECT_EQ(m.size(), MetricNames(SweepSpec{}).size());
  for (const auto& name : MetricNames(SweepSpec{})) EXPECT_EQ(m.count(name), 1u) << name;
  EXPECT_EQ(m.at("steady_rms_m"), 1.5e-5);
  EXPECT_EQ(m.at("steady_max_m"), 3.0e-5);
  EXPECT_EQ(m.at("settle_time_sec"), 2.25);
  EXPECT_EQ(m.at("frames_done"), 250);
  EXPECT_EQ(m.at("frames_valid"), 240);
  EXPECT_EQ(m.at("frames_invalid"), 4);
  EXPECT_EQ(m.at("frames_dropped"), 6);
  EXPECT_EQ(m.at("feature_error_rms_px"), 0.21);
  EXPECT_EQ(m.at("linear_steady_rms_m"), 1.0e-5);
  EXPECT_EQ(m.at("steady_rms_vs_linear"), 1.5e-5 / 1.0e-5);
  EXPECT_EQ(m.at("realtime_factor"), 2.5);
  EXPECT_EQ(m.at("wall_sec"), 4.5);
  // No switch (the controller has none): its figures are NaN, not the fields' zeros.
  for (const char* k : {"error_at_switch_m", "peak_after_switch_m", "settle_after_switch_sec"})
    EXPECT_TRUE(std::isnan(m.at(k))) << k;
}

TEST(CollectPoint, TheSwitchFiguresOfTheFeedforwardController) {
  summary::RunSummary s = Finished();
  s.loop->errors->switch_instant_sec = 3.0;
  s.loop->errors->error_at_switch_m = 2e-3;
  s.loop->errors->peak_after_switch_m = 4e-3;
  s.loop->errors->settle_after_switch_sec = 0.5;
  const auto m = Collect(s);
  EXPECT_EQ(m.at("error_at_switch_m"), 2e-3);
  EXPECT_EQ(m.at("peak_after_switch_m"), 4e-3);
  EXPECT_EQ(m.at("settle_after_switch_sec"), 0.5);
}

TEST(CollectPoint, WhatTheSummaryLacksIsNaN) {
  summary::RunSummary s = Finished();
  s.linear.reset();
  s.run_wall_sec.reset();
  s.loop->errors.reset();
  auto m = Collect(s);
  for (const char* k :
       {"steady_rms_m", "steady_max_m", "settle_time_sec", "linear_steady_rms_m", "steady_rms_vs_linear", "wall_sec"})
    EXPECT_TRUE(std::isnan(m.at(k))) << k;
  EXPECT_EQ(m.at("frames_valid"), 240);
  // A run that never reached the frame loop: only what the launcher knows.
  s.loop.reset();
  m = Collect(s);
  for (const auto& [k, v] : m) {
    if (k != "frames_done") {
      EXPECT_TRUE(std::isnan(v)) << k;
    }
  }
  EXPECT_EQ(m.at("frames_done"), 250);
}

// The figures are the same read back from summary.json (a non-finite one is null there, NaN again).
TEST(CollectPoint, TheSameFromSummaryJson) {
  summary::RunSummary s = Finished();
  s.loop->feature_error_rms_px = std::nan("");
  const auto direct = Collect(s);
  const auto read = Collect(summary::RunSummary::FromJson(io::ParseJson(io::DumpJson(s.ToJson(), 2))));
  ASSERT_EQ(read.size(), direct.size());
  for (const auto& [k, v] : direct) {
    if (std::isnan(v)) {
      EXPECT_TRUE(std::isnan(read.at(k))) << k;
    } else {
      EXPECT_EQ(read.at(k), v) << k;
    }
  }
}

class PointIsDoneTest : public test::ScratchDirTest {
 protected:
  SweepPoint Point() const {
    SweepPoint p;
    p.dir = dir().string();
    p.scenario.resolved_hash = "0123abcd";
    return p;
  }
  void WriteSummary(const io::Json& j) const { Write("summary.json", io::DumpJson(j, 2)); }
};

TEST_F(PointIsDoneTest, ACompleteSummaryOfThisScenarioWithTheProcessesExitStatus) {
  EXPECT_FALSE(PointIsDone(Point()));  // no summary.json
  const summary::RunSummary done = Finished();
  WriteSummary(done.ToJson());
  EXPECT_TRUE(PointIsDone(Point()));

  summary::RunSummary s = done;
  s.complete = false;
  WriteSummary(s.ToJson());
  EXPECT_FALSE(PointIsDone(Point()));
  s = done;
  s.scenario_hash = "ffffffff";  // another scenario's run
  WriteSummary(s.ToJson());
  EXPECT_FALSE(PointIsDone(Point()));
  s = done;
  s.exit_status.reset();  // the controller's summary, before mrvs_run completed it
  WriteSummary(s.ToJson());
  EXPECT_FALSE(PointIsDone(Point()));
}

// A point whose files another run removed (two runs crossing in its folder) is not done, whatever its
// summary says.
TEST_F(PointIsDoneTest, EveryFileTheSummaryListsMustBeThere) {
  summary::RunSummary done = Finished();
  done.files = std::vector<std::string>{"errors.csv", "frames.csv", "summary.json"};
  WriteSummary(done.ToJson());
  EXPECT_FALSE(PointIsDone(Point())) << "errors.csv and frames.csv are missing";
  EXPECT_EQ(WhyNotDone(Point()), "errors.csv, which summary.json lists, is missing");
  Write("errors.csv", "t_sec\n0\n");
  EXPECT_FALSE(PointIsDone(Point())) << "frames.csv is missing";
  Write("frames.csv", "frame\n0\n");
  EXPECT_TRUE(PointIsDone(Point()));
  done.files.reset();  // a summary that lists nothing: only itself to check
  WriteSummary(done.ToJson());
  EXPECT_TRUE(PointIsDone(Point()));
}

TEST_F(PointIsDoneTest, ASummaryThatCannotBeReadIsNotDone) {
  Write("summary.json", "{\"complete\": tru");
  EXPECT_FALSE(PointIsDone(Point()));
  io::Json j = Finished().ToJson();
  j["complete"] = "true";
  WriteSummary(j);
  EXPECT_FALSE(PointIsDone(Point()));
  j = Finished().ToJson();
  j["frames_valid"] = "240";  // any value of the wrong kind
  WriteSummary(j);
  EXPECT_FALSE(PointIsDone(Point()));
  WriteSummary(io::Json::array());
  EXPECT_FALSE(PointIsDone(Point()));
  EXPECT_EQ(WhyNotDone(Point()), dir().string() + "/summary.json: summary.json: the document: not an object")
      << "the reason, for the sweep's table";
}

}  // namespace
}  // namespace mrvs::experiment
