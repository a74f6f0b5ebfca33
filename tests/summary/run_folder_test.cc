#include "mrvs/summary/run_folder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "mrvs/io/json.h"
#include "mrvs/summary/run_summary.h"
#include "mrvs/test/test_util.h"

namespace mrvs::summary {
namespace {

// The library's table is scripts/plot/run_folder.json as it is now (the page script reads that file): a
// build whose embedded copy is stale fails here.
TEST(RunFolder, TheEmbeddedTableIsTheSourceTreesFile) {
  const io::Json j = io::ParseJson(test::ReadFile(std::string(MRVS_SOURCE_DIR) + "/scripts/plot/run_folder.json"));
  ASSERT_EQ(RunFiles().size(), j.at("run").size());
  for (size_t i = 0; i < RunFiles().size(); ++i) {
    EXPECT_EQ(RunFiles()[i].key, j["run"][i]["key"].get<std::string>()) << i;
    EXPECT_EQ(RunFiles()[i].name, j["run"][i]["name"].get<std::string>()) << i;
    EXPECT_EQ(RunFiles()[i].what, j["run"][i]["what"].get<std::string>()) << i;
  }
  ASSERT_EQ(EarlierRunFiles().size(), j.at("earlier").size());
}

// Each file has a name of its own, and none is also a name of what earlier versions wrote.
TEST(RunFolder, NamesAreDistinctAndNoneIsAnEarlierOne) {
  std::set<std::string> names;
  for (const RunFileSpec& f : RunFiles()) {
    EXPECT_FALSE(f.name.empty());
    EXPECT_FALSE(f.what.empty()) << f.name;
    EXPECT_EQ(FileName(f.file), f.name);
    EXPECT_TRUE(names.insert(f.name).second) << f.name << " twice";
  }
  for (const std::string& e : EarlierRunFiles()) EXPECT_EQ(names.count(e), 0u) << e;
}

// The names the run's readers rely on (summary.json, the e2e tests, users' scripts), and where InRun puts them.
TEST(RunFolder, TheNamesUsersKnow) {
  EXPECT_EQ(FileName(RunFile::kErrors), "errors.csv");
  EXPECT_EQ(FileName(RunFile::kFrames), "frames.csv");
  EXPECT_EQ(FileName(RunFile::kSummary), "summary.json");
  EXPECT_EQ(FileName(RunFile::kCameraVideo), "camera.mp4");
  EXPECT_EQ(FileName(RunFile::kWorldVideo), "world.mp4");
  EXPECT_EQ(InRun("out/run", RunFile::kScenario), "out/run/scenario.yaml");
  EXPECT_EQ(InRun(InRun("d", RunFile::kLinear), RunFile::kErrors), "d/linear/errors.csv");
}

// The CSV headers come from the table; the readers' column names are among them.
TEST(RunFolder, TheCsvFilesColumnsComeFromTheTable) {
  const std::vector<std::string> errors = Columns(RunFile::kErrors);
  ASSERT_EQ(errors.size(), 15u);
  EXPECT_EQ(errors.front(), "t_sec");
  for (const char* c : {column::kTime, column::kTargetX, column::kTargetY, column::kErrorX, column::kErrorY})
    EXPECT_NE(std::find(errors.begin(), errors.end(), c), errors.end()) << c;
  EXPECT_EQ(LinearErrorColumns(),
            (std::vector<std::string>{"t_sec", "p_WO_x", "p_WO_y", "p_WC_x", "p_WC_y", "e_x", "e_y"}));
  // frames.csv: N inputs per axis where the table says u_x_{j}, u_y_{j}.
  const std::vector<std::string> frames = Columns(RunFile::kFrames, 3);
  ASSERT_EQ(frames.size(), 16u + 2 * 3);
  EXPECT_EQ(std::vector<std::string>(frames.begin() + 12, frames.begin() + 18),
            (std::vector<std::string>{"u_x_1", "u_x_2", "u_x_3", "u_y_1", "u_y_2", "u_y_3"}));
  EXPECT_EQ(frames.back(), "reason");
  EXPECT_EQ(Columns(RunFile::kFrames, 4).size(), 16u + 2 * 4);
  // timing.csv: the frame, then the stages summary.json gives medians of, in their order.
  std::vector<std::string> timing = {"frame"};
  timing.insert(timing.end(), kStageNames.begin(), kStageNames.end());
  EXPECT_EQ(Columns(RunFile::kTiming), timing);
  for (const RunFileSpec& f : RunFiles())
    for (const ColumnSpec& c : f.columns) EXPECT_FALSE(c.what.empty()) << f.name << ": " << c.name;
  EXPECT_DEATH(Columns(RunFile::kSummary), "run_folder.json: summary.json has no columns");
}

}  // namespace
}  // namespace mrvs::summary
