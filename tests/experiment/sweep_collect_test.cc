// A sweep folder planned (WritePlan) and collected (CollectSweep) from points that are done, failed and
// pending: its rows, and every file in it named by the sweep folder's table (summary/sweep_folder.h).
#include "mrvs/experiment/sweep_collect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "mrvs/experiment/sweep_figures.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"
#include "mrvs/summary/sweep_folder.h"
#include "mrvs/test/test_util.h"

namespace mrvs::experiment {
namespace {

namespace fs = std::filesystem;
using summary::PointFile;
using summary::SweepFile;

// A Fig. 10 sweep of 6 points: both controllers at k = 1, 2, 3.
constexpr const char* kSweep = R"(base: {base}
set:
  target: {{type: sine, center_m: [0.285148, 0.402098], period_sec: 1.0, amplitude_m: [0.005, 0.0], disc_radius_m: 0.02}}
grid:
  controller.type: [multirate_feedback_repetitive, single_rate]
zip:
  target.order: [1, 2, 3]
  controller.harmonics: [[1], [2], [3]]
  duration_sec: [3, 4, 5]
analysis: [fig10]
)";

// What a finished run leaves in its folder for collect: a complete summary of its scenario.
void Finish(const SweepPoint& p) {
  summary::RunSummary s;
  s.scenario = p.scenario.name;
  s.scenario_hash = p.scenario.resolved_hash;
  s.complete = true;
  s.frames_done = 75;
  summary::LoopFigures& l = s.loop.emplace();
  l.frames_total = 75;
  l.frames_valid = 75;
  l.feature_error_rms_px = 0.05;
  summary::ErrorMetrics e;
  e.steady_rms_m = 1e-5 * (p.index + 1);
  e.steady_max_m = 2e-5;
  e.settle_time_sec = 1.5;
  l.errors = e;
  l.simulated_sec = 3;
  l.wall_sec = 1;
  s.run_wall_sec = 1.5;
  s.exit_status = std::map<std::string, int>{{"camera", 0}, {"controller", 0}};
  io::WriteJson(summary::InRun(p.dir, summary::RunFile::kSummary), s.ToJson());
}

// Whether the table names the file at `rel` (a path in the sweep folder): a file or folder of the sweep
// folder, or in a point's folder what it holds beside its run's files or one of the run's.
bool Named(const std::string& rel) {
  for (const summary::SweepFileSpec& f : summary::SweepFiles())
    if (summary::Matches(f.name, rel)) return true;
  const std::string points = summary::FileName(SweepFile::kPoints) + "/";
  if (rel.rfind(points, 0) != 0) return false;
  const std::string in_point = rel.substr(points.size());
  if (in_point.find('/') == std::string::npos) return true;  // a point's folder
  const std::string name = in_point.substr(in_point.find('/') + 1);
  for (const summary::SweepFileSpec& f : summary::PointFiles())
    if (f.name == name) return true;
  for (const summary::RunFileSpec& f : summary::RunFiles())
    if (f.name == name) return true;
  return false;
}

TEST(CollectSweep, EveryFileOfTheSweepFolderIsInTheTable) {
  const std::string work = test::FreshDir("_work"), dir = test::FreshDir("_sweep");
  const std::string file = work + "/fig10.yaml";
  std::ofstream(file) << fmt::format(kSweep,
                                     fmt::arg("base", std::string(MRVS_SOURCE_DIR) + "/config/paper_fig10.yaml"));
  const SweepSpec spec = LoadSweep(file);
  const std::vector<SweepPoint> points = PlanSweep(spec, dir);
  ASSERT_EQ(points.size(), 6u);
  WritePlan(spec, points, dir, "");
  for (const int i : {0, 1, 3, 4}) Finish(points[static_cast<size_t>(i)]);
  PointStatus failed;
  failed.name = points[2].name;
  failed.index = 2;
  failed.status = PointState::kFailed;
  failed.exit_status = 1;
  failed.error = "mrvs_run exit 1";
  failed.Write(summary::InPoint(points[2].dir, PointFile::kStatus));

  const CollectReport r = CollectSweep(dir, SweepPlan::Read(summary::InSweep(dir, SweepFile::kPlan)));
  EXPECT_EQ(r.done, 4);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.pending, 1);
  EXPECT_EQ(r.failures, std::vector<std::string>{points[2].name + ": mrvs_run exit 1"});
  EXPECT_TRUE(r.fig10);
  EXPECT_EQ(r.plot_error, "");

  // The rows: sweep.csv and sweep.json's results, one per point in the plan's order.
  const io::CsvText csv = io::ReadCsvText(summary::InSweep(dir, SweepFile::kTable));
  ASSERT_EQ(csv.rows.size(), 6u);
  EXPECT_EQ(csv.columns.front(), "point");
  EXPECT_EQ(csv.rows[2][1], "failed");
  EXPECT_EQ(csv.rows[2].back(), "mrvs_run exit 1");
  EXPECT_EQ(csv.rows[5][1], "pending");
  const SweepPlan collected = SweepPlan::Read(summary::InSweep(dir, SweepFile::kPlan));
  ASSERT_TRUE(collected.collected);
  const std::vector<PointResult>& rows = collected.collected->results;
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].status, PointState::kDone);
  EXPECT_EQ(rows[2].status, PointState::kFailed);
  EXPECT_EQ(rows[2].error, "mrvs_run exit 1");
  EXPECT_TRUE(rows[2].metrics.empty());
  EXPECT_EQ(rows[5].status, PointState::kPending);
  EXPECT_EQ(ValueOf(rows[4].values, kOrderKey), "2");
  EXPECT_EQ(collected.collected->done, 4);

  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    files.push_back(rel);
    EXPECT_TRUE(Named(rel)) << rel << " is not in the sweep folder's table (scripts/plot/run_folder.json)";
  }
  auto has = [&](const std::string& rel) { return std::find(files.begin(), files.end(), rel) != files.end(); };
  for (const SweepFile f : {SweepFile::kPlan, SweepFile::kTable, SweepFile::kFig10Table, SweepFile::kFig10Figure})
    EXPECT_TRUE(has(summary::FileName(f))) << summary::FileName(f);
  EXPECT_TRUE(has(fs::path(summary::InSweep("", SweepFile::kMetricFigure,
                                            {{"metric", "steady_rms_m"}, {"key", SafeName(kOrderKey)}}))
                      .filename()
                      .string()));
  for (const SweepPoint& p : points)
    EXPECT_TRUE(fs::is_regular_file(summary::InPoint(p.dir, PointFile::kScenario))) << p.name;
}

// A figure an earlier version drew (a PNG) is removed when the figures are drawn again; other files stay.
TEST(CollectSweep, TheFiguresOfEarlierVersionsGo) {
  const std::string dir = test::FreshDir();
  for (const std::string name : {"steady_rms_m_vs_seed.png", "fig10_pipeline.png", "notes.txt", "steady.png"})
    std::ofstream(dir + "/" + name) << "x";
  DrawSweepFigures(dir, SweepFigureInput{}, {});
  EXPECT_FALSE(fs::exists(dir + "/steady_rms_m_vs_seed.png"));
  EXPECT_FALSE(fs::exists(dir + "/fig10_pipeline.png"));
  EXPECT_TRUE(fs::exists(dir + "/notes.txt"));
  EXPECT_TRUE(fs::exists(dir + "/steady.png"));
}

}  // namespace
}  // namespace mrvs::experiment
