// The sweep folder's documents, sweep.json (SweepPlan) and point.json (PointStatus): written and read back
// from one list of keys, laid out as the sweeps of earlier versions wrote them, and a document that is not
// one refused with one line naming the file and the key.
#include "mrvs/experiment/sweep_plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "mrvs/common/cli.h"
#include "mrvs/io/json.h"
#include "mrvs/summary/sweep_folder.h"
#include "mrvs/test/test_util.h"

namespace mrvs::experiment {
namespace {

namespace fs = std::filesystem;

SweepPlan Planned() {
  SweepPlan p;
  p.sweep_file = "/work/sweeps/noise.yaml";
  p.base = "/work/config/default.yaml";
  p.mrvs_version = "1.2.3";
  p.git_describe = "v1.2.3-4-gabcdef0";
  p.lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  // Not in alphabetical order: the document keeps the plan's order.
  p.swept_keys = {"controller.type", "camera.noise_stddev", "seed"};
  p.zip_keys = {};
  p.metrics = {"steady_rms_m", "frames_valid", "wall_sec"};
  p.analysis = {"error_ratio"};
  p.points.push_back({0,
                      "p000-1a2b3c4d",
                      {{"controller.type", "single_rate"}, {"camera.noise_stddev", "0"}, {"seed", "1"}},
                      {"output.video=false", "controller.type=single_rate"},
                      "0123abcd"});
  p.points.push_back({1,
                      "p001-5e6f7a8b",
                      {{"controller.type", "single_rate"}, {"camera.noise_stddev", "2"}, {"seed", "1"}},
                      {"output.video=false"},
                      "4567ef01"});
  return p;
}

SweepResults Collected() {
  SweepResults r;
  PointResult done{"p000-1a2b3c4d", 0, PointState::kDone, "", {{"controller.type", "single_rate"}}, {}};
  done.metrics = {{"steady_rms_m", 1.5e-5}, {"frames_valid", 240}, {"wall_sec", std::nan("")}};
  PointResult failed{"p001-5e6f7a8b", 1, PointState::kFailed, "mrvs_run exit 1", {{"controller.type", "x"}}, {}};
  r.results = {done, failed};
  r.done = 1;
  r.failed = 1;
  return r;
}

PointStatus Ended() {
  PointStatus s;
  s.name = "p003-0badf00d";
  s.index = 3;
  s.status = PointState::kFailed;
  s.exit_status = 1;
  s.error = "mrvs_camera exit 1: crashed on purpose";
  s.wall_sec = 1.25;
  s.host = "node7";
  return s;
}

std::string Text(const io::Json& j) { return io::DumpJson(j, 2); }

TEST(SweepPlan, ReadBackAsWritten) {
  SweepPlan p = Planned();
  p.last_run = PoolRun{2, 8, 1, 12.5};
  p.collected = Collected();
  const std::string text = Text(p.ToJson());
  const SweepPlan back = SweepPlan::FromJson(io::ParseJson(text), "sweep.json");
  EXPECT_EQ(Text(back.ToJson()), text);
  EXPECT_EQ(back.swept_keys, p.swept_keys);
  ASSERT_EQ(back.points.size(), 2u);
  EXPECT_EQ(back.points[1].name, "p001-5e6f7a8b");
  EXPECT_EQ(back.points[1].values, p.points[1].values);
  EXPECT_EQ(ValueOf(back.points[0].values, "camera.noise_stddev"), "0");
  EXPECT_EQ(ValueOf(back.points[0].values, "target.order"), "");
  ASSERT_TRUE(back.last_run && back.collected);
  EXPECT_EQ(back.last_run->points_run, 8);
  EXPECT_EQ(back.collected->results[1].status, PointState::kFailed);
  EXPECT_TRUE(std::isnan(back.collected->results[0].metrics[2].second));  // null in the file
}

TEST(SweepPlan, WithoutTheRunAndTheResultsTheirKeysAreAbsent) {
  const io::Json j = Planned().ToJson();
  EXPECT_FALSE(j.contains("last_run"));
  EXPECT_FALSE(j.contains("results"));
  EXPECT_FALSE(j.contains("done"));
  const SweepPlan back = SweepPlan::FromJson(j, "sweep.json");
  EXPECT_FALSE(back.last_run);
  EXPECT_FALSE(back.collected);
}

// The layout of the files that earlier versions wrote field by field: the same keys in the same order, the
// same numbers (counts as integers, NaN as null), so that a sweep's files are the same bytes.
TEST(SweepPlan, TheLayoutOfEarlierVersions) {
  SweepSpec spec;
  spec.file = "sweeps/../sweeps/noise.yaml";
  spec.base = "config/default.yaml";
  spec.grid = {{"controller.type", {"single_rate"}}, {"camera.noise_stddev", {"0", "2"}}};
  spec.zip = {{"duration_sec", {"1"}}};
  spec.seeds = {1};
  SweepPoint sp;
  sp.index = 0;
  sp.name = "p000-1a2b3c4d";
  sp.values = {{"controller.type", "single_rate"}, {"camera.noise_stddev", "0"}};
  sp.overrides = {"output.video=false"};
  sp.scenario.resolved_hash = "0123abcd";
  SweepPlan p = SweepPlan::Of(spec, {sp}, "");
  const io::Json point = {{"index", 0},
                          {"name", "p000-1a2b3c4d"},
                          {"values", {{"controller.type", "single_rate"}, {"camera.noise_stddev", "0"}}},
                          {"overrides", {"output.video=false"}},
                          {"scenario_hash", "0123abcd"}};
  io::Json expected = {{"sweep_file", fs::absolute("sweeps/noise.yaml").lexically_normal().string()},
                       {"base", fs::absolute("config/default.yaml").lexically_normal().string()},
                       {"mrvs_version", cli::Version()},
                       {"git_describe", cli::GitDescribe()},
                       {"lcm_url", ""},
                       {"swept_keys", {"controller.type", "camera.noise_stddev", "duration_sec", "seed"}},
                       {"zip_keys", {"duration_sec"}},
                       {"metrics", MetricNames(spec)},
                       {"analysis", io::Json::array()},
                       {"points", io::Json::array({point})}};
  EXPECT_EQ(Text(p.ToJson()), Text(expected));

  p.last_run = PoolRun{2, 1, 0, 3.5};
  expected["last_run"] = {{"jobs", 2}, {"points_run", 1L}, {"failed", 0L}, {"pool_wall_sec", 3.5}};
  PointResult r{"p000-1a2b3c4d", 0, PointState::kDone, "", {{"controller.type", "single_rate"}}, {}};
  r.metrics = {{"steady_rms_m", 2.0}, {"frames_done", 250.0}, {"frames_valid", std::nan("")}, {"wall_sec", 1.0}};
  p.collected = SweepResults{{r}, 1, 0, 0};
  expected["results"] = {
      {{"name", "p000-1a2b3c4d"},
       {"index", 0},
       {"status", "done"},
       {"error", ""},
       {"values", {{"controller.type", "single_rate"}}},
       {"metrics", {{"steady_rms_m", 2.0}, {"frames_done", 250}, {"frames_valid", std::nan("")}, {"wall_sec", 1.0}}}}};
  expected["done"] = 1;
  expected["failed"] = 0;
  expected["pending"] = 0;
  EXPECT_EQ(Text(p.ToJson()), Text(expected));
  EXPECT_NE(Text(p.ToJson()).find("\"frames_done\": 250,"), std::string::npos);
  EXPECT_NE(Text(p.ToJson()).find("\"steady_rms_m\": 2.0,"), std::string::npos);
  EXPECT_NE(Text(p.ToJson()).find("\"frames_valid\": null,"), std::string::npos);
}

TEST(PointStatus, ReadBackAsWrittenInTheLayoutOfEarlierVersions) {
  const PointStatus s = Ended();
  const io::Json expected = {{"name", "p003-0badf00d"},
                             {"index", 3},
                             {"status", "failed"},
                             {"exit_status", 1},
                             {"error", "mrvs_camera exit 1: crashed on purpose"},
                             {"wall_sec", 1.25},
                             {"host", "node7"}};
  EXPECT_EQ(Text(s.ToJson()), Text(expected));
  const PointStatus back = PointStatus::FromJson(s.ToJson(), "point.json");
  EXPECT_EQ(Text(back.ToJson()), Text(expected));
  EXPECT_EQ(back.status, PointState::kFailed);
  EXPECT_EQ(back.error, s.error);
  EXPECT_EQ(back.wall_sec, 1.25);
}

TEST(PointStatus, EveryState) {
  for (const PointState st : {PointState::kDone, PointState::kFailed, PointState::kInterrupted, PointState::kPending}) {
    PointStatus s = Ended();
    s.status = st;
    EXPECT_EQ(s.ToJson()["status"], PointStateName(st));
    EXPECT_EQ(PointStatus::FromJson(s.ToJson(), "point.json").status, st) << PointStateName(st);
  }
}

// A key that is missing or of another kind: one line, naming the document and the key's place in it.
TEST(SweepPlan, AnUnsoundDocumentNamesTheFileAndTheKey) {
  const io::Json good = Planned().ToJson();
  auto error = [](const io::Json& j) { return test::RunErrorOf([&] { SweepPlan::FromJson(j, "d/sweep.json"); }); };
  io::Json j = good;
  j.erase("swept_keys");
  EXPECT_EQ(error(j), "d/sweep.json: swept_keys: missing");
  j = good;
  j["points"][1].erase("scenario_hash");
  EXPECT_EQ(error(j), "d/sweep.json: points[1].scenario_hash: missing");
  j = good;
  j["points"][0]["values"]["seed"] = 1;
  EXPECT_EQ(error(j), "d/sweep.json: points[0].values.seed: not a string");
  j = good;
  j["swept_keys"][2] = true;
  EXPECT_EQ(error(j), "d/sweep.json: swept_keys[2]: not a string");
  j = good;
  j["points"] = "none";
  EXPECT_EQ(error(j), "d/sweep.json: points: not a list");
  j = good;
  j["points"][0]["index"] = 0.5;
  EXPECT_EQ(error(j), "d/sweep.json: points[0].index: not a whole number");
  j = good;
  j["last_run"] = {{"jobs", 2}, {"points_run", 1}, {"failed", 0}};
  EXPECT_EQ(error(j), "d/sweep.json: last_run.pool_wall_sec: missing");
  j = good;
  j["results"] = io::Json::array();
  EXPECT_EQ(error(j), "d/sweep.json: done: missing");
  EXPECT_EQ(error(io::Json::array()), "d/sweep.json: the document: not an object");
  // What the plans of early versions lack is read as its default.
  j = good;
  j.erase("lcm_url");
  j.erase("zip_keys");
  EXPECT_EQ(error(j), "no error");
  EXPECT_EQ(SweepPlan::FromJson(j, "d/sweep.json").lcm_url, "");
}

TEST(PointStatus, AnUnsoundDocumentNamesTheFileAndTheKey) {
  auto error = [](const io::Json& j) { return test::RunErrorOf([&] { PointStatus::FromJson(j, "p/point.json"); }); };
  io::Json j = Ended().ToJson();
  j.erase("host");
  EXPECT_EQ(error(j), "p/point.json: host: missing");
  j = Ended().ToJson();
  j["status"] = "running";
  EXPECT_EQ(error(j), "p/point.json: status: 'running' is not one of done, failed, interrupted, pending");
  j = Ended().ToJson();
  j["wall_sec"] = "1.25";
  EXPECT_EQ(error(j), "p/point.json: wall_sec: not a number");
}

class SweepFilesTest : public test::ScratchDirTest {};

TEST_F(SweepFilesTest, ReadingAFileNamesIt) {
  const std::string plan = Write("sweep.json", "{\"sweep_file\": 3}");
  EXPECT_EQ(test::RunErrorOf([&] { SweepPlan::Read(plan); }), plan + ": sweep_file: not a string");
  const std::string cut = Write("cut.json", "{\"name\": ");
  EXPECT_NE(test::RunErrorOf([&] { PointStatus::Read(cut); }).find(cut + ": JSON parse error"), std::string::npos);

  // A point folder's point.json: none where it is missing or unsound (the point's state is its summary's).
  const std::string point_dir = dir().string();
  EXPECT_FALSE(ReadPointStatus(point_dir));
  Write(summary::FileName(summary::PointFile::kStatus), "{\"name\": \"p\"}");
  EXPECT_FALSE(ReadPointStatus(point_dir));
  Ended().Write(summary::InPoint(point_dir, summary::PointFile::kStatus));
  ASSERT_TRUE(ReadPointStatus(point_dir));
  EXPECT_EQ(ReadPointStatus(point_dir)->error, Ended().error);

  Planned().Write(summary::InSweep(point_dir, summary::SweepFile::kPlan));
  EXPECT_EQ(Text(SweepPlan::Read(summary::InSweep(point_dir, summary::SweepFile::kPlan)).ToJson()),
            Text(Planned().ToJson()));
  EXPECT_EQ(test::ReadFile(summary::InSweep(point_dir, summary::SweepFile::kPlan)), Text(Planned().ToJson()) + "\n");
}

}  // namespace
}  // namespace mrvs::experiment
