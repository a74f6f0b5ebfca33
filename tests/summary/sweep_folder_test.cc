#include "mrvs/summary/sweep_folder.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "mrvs/io/json.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/test/test_util.h"

namespace mrvs::summary {
namespace {

// The library's sweep section is scripts/plot/run_folder.json's as it is now (report.py reads that file).
TEST(SweepFolder, TheEmbeddedTableIsTheSourceTreesFile) {
  const io::Json j =
      io::ParseJson(test::ReadFile(std::string(MRVS_SOURCE_DIR) + "/scripts/plot/run_folder.json")).at("sweep");
  for (const auto& [list, section] :
       {std::make_pair(&SweepFiles(), "folder"), std::make_pair(&PointFiles(), "point")}) {
    ASSERT_EQ(list->size(), j.at(section).size()) << section;
    for (size_t i = 0; i < list->size(); ++i) {
      EXPECT_EQ((*list)[i].key, j[section][i]["key"].get<std::string>()) << section << i;
      EXPECT_EQ((*list)[i].name, j[section][i]["name"].get<std::string>()) << section << i;
      EXPECT_EQ((*list)[i].what, j[section][i]["what"].get<std::string>()) << section << i;
    }
  }
  ASSERT_EQ(EarlierSweepFiles().size(), j.at("earlier").size());
}

// Each file has a name of its own, none a name of the run's (a point's folder is a run folder) nor of what
// earlier versions wrote.
TEST(SweepFolder, NamesAreDistinct) {
  std::set<std::string> names;
  for (const RunFileSpec& f : RunFiles()) names.insert(f.name);
  for (const auto* list : {&SweepFiles(), &PointFiles()})
    for (const SweepFileSpec& f : *list) {
      EXPECT_FALSE(f.name.empty());
      EXPECT_FALSE(f.what.empty()) << f.name;
      EXPECT_TRUE(names.insert(f.name).second) << f.name << " twice";
    }
  for (const std::string& e : EarlierSweepFiles()) EXPECT_EQ(names.count(e), 0u) << e;
}

// The names the sweep's readers rely on (bench/sweep.sh, the e2e tests, users' scripts), and where InSweep,
// PointDir and InPoint put them.
TEST(SweepFolder, TheNamesUsersKnow) {
  EXPECT_EQ(FileName(SweepFile::kPlan), "sweep.json");
  EXPECT_EQ(FileName(SweepFile::kTable), "sweep.csv");
  EXPECT_EQ(FileName(SweepFile::kPage), "sweep.html");
  EXPECT_EQ(FileName(PointFile::kStatus), "point.json");
  EXPECT_EQ(FileName(PointFile::kScenario), "point.yaml");
  EXPECT_EQ(InSweep("out/s", SweepFile::kFig10Table), "out/s/fig10_pipeline.csv");
  EXPECT_EQ(InSweep("out/s", SweepFile::kSlurmJob), "out/s/slurm/job_id");
  EXPECT_EQ(InSweep("d", SweepFile::kMetricFigure, {{"metric", "steady_rms_m"}, {"key", "seed"}}),
            "d/steady_rms_m_vs_seed.svg");
  EXPECT_EQ(InSweep("d", SweepFile::kLaterWorkerLog, {{"start", "2"}, {"slot", "0"}}), "d/camera_workers/slot0-2.log");
  EXPECT_EQ(InSweep("/abs/d", SweepFile::kSlurmTaskOutput, {{"task", "%a"}}), "/abs/d/slurm/task_%a.out");
  EXPECT_EQ(PointDir("out/s", "p000-1a2b3c4d"), "out/s/points/p000-1a2b3c4d");
  EXPECT_EQ(InPoint(PointDir("d", "p1"), PointFile::kLog), "d/points/p1/run.log");
}

TEST(SweepFolder, ANameMatchesItsPattern) {
  const std::string figure = FileName(SweepFile::kMetricFigure);
  EXPECT_TRUE(Matches(figure, "steady_rms_m_vs_camera_noise_stddev.svg"));
  EXPECT_TRUE(Matches(figure, "a_vs_.svg"));  // a part may be empty
  EXPECT_FALSE(Matches(figure, "steady_rms_m_vs_seed.png"));
  EXPECT_FALSE(Matches(figure, "steady_rms_m.svg"));
  EXPECT_TRUE(Matches(FileName(SweepFile::kPlan), "sweep.json"));
  EXPECT_FALSE(Matches(FileName(SweepFile::kPlan), "sweep.json.tmp"));
  EXPECT_TRUE(Matches(FileName(SweepFile::kWorkerLog), "camera_workers/slot3.log"));
  EXPECT_TRUE(Matches("{a}{b}", ""));
}

// A comparison's files: the names users and report.py know, each once, none an earlier one.
TEST(CompareFolder, NamesFromTheTable) {
  EXPECT_EQ(FileName(CompareFile::kTable), "compare.csv");
  EXPECT_EQ(FileName(CompareFile::kSummary), "compare.json");
  EXPECT_EQ(FileName(CompareFile::kPage), "compare.html");
  EXPECT_EQ(InCompare("out/cmp", CompareFile::kErrorsFigure), "out/cmp/compare_errors.svg");
  EXPECT_EQ(InCompare("out/cmp", CompareFile::kSteadyFigure), "out/cmp/compare_steady.svg");
  std::set<std::string> names;
  for (const SweepFileSpec& f : CompareFiles()) {
    EXPECT_FALSE(f.what.empty()) << f.name;
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
  }
  EXPECT_EQ(names.size(), 5u);
  for (const std::string& e : EarlierCompareFiles()) EXPECT_EQ(names.count(e), 0u) << e;
}

}  // namespace
}  // namespace mrvs::summary
