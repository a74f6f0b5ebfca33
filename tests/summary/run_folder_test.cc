#include "mrvs/summary/run_folder.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "mrvs/io/json.h"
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

}  // namespace
}  // namespace mrvs::summary
