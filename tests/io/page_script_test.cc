// The page script's runners (io/page_script.h), with small scripts of the test's own in place of matplotlib's
// (MRVS_PLOT_DIR): what runs, with which arguments, and what a failure says.
#include "mrvs/io/page_script.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

#include "mrvs/common/error.h"
#include "mrvs/test/test_util.h"

namespace mrvs::io {
namespace {

using ::testing::HasSubstr;

// Writes "plotted <args>" to <dir>/out.txt: at once, or with --wait once told "go" on its stdin; a first
// argument "fail" makes it fail with a last line.
constexpr char kScript[] = R"(import sys
args = [a for a in sys.argv[1:] if a != "--wait"]
if "--wait" in sys.argv[1:] and sys.stdin.readline().strip() != "go":
    sys.exit(0)
if args and args[0] == "fail":
    print("the data cannot be read", file=sys.stderr)
    sys.exit(3)
with open(args[-1] + "/out.txt", "w") as f:
    f.write("plotted " + " ".join(args))
)";

class Plot : public test::ScratchDirTest {
 protected:
  Plot() : ScratchDirTest("plot_test") {}
  void SetUp() override {
    ScratchDirTest::SetUp();
    Write("fake.py", kScript);
    plot_dir_.emplace("MRVS_PLOT_DIR", dir().c_str());
  }
  void TearDown() override {
    plot_dir_.reset();
    ScratchDirTest::TearDown();
  }
  std::string Output() const { return test::ReadFile((dir() / "out.txt").string()); }

 private:
  std::optional<test::ScopedEnv> plot_dir_;  // the scripts' folder while the test runs
};

TEST_F(Plot, RunsTheScriptWithItsArguments) {
  RunPageScript("fake.py", {"a", dir().string()});
  EXPECT_EQ(Output(), "plotted a " + dir().string());
}

TEST_F(Plot, AnEarlyPlotDrawsOnlyWhenToldToGo) {
  {
    EarlyPage plot("fake.py", {"a", dir().string()});
    // Started: it waits for its word, and has written nothing yet.
    EXPECT_FALSE(std::filesystem::exists(dir() / "out.txt"));
    const PageUsage usage = plot.Go();
    EXPECT_GT(usage.max_rss_kb, 0);
  }
  EXPECT_EQ(Output(), "plotted a " + dir().string());
}

TEST_F(Plot, AnEarlyPlotNeverToldToGoEndsWithoutDrawing) {
  { EarlyPage plot("fake.py", {"a", dir().string()}); }
  EXPECT_FALSE(std::filesystem::exists(dir() / "out.txt"));
}

TEST_F(Plot, AFailureSaysHowItEndedAndItsLastLine) {
  EarlyPage plot("fake.py", {"fail", dir().string()});
  try {
    plot.Go();
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_EQ(std::string(e.what()), "plot fake.py failed (exit 3): the data cannot be read");
  }
  try {
    RunPageScript("fake.py", {"fail", dir().string()});
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_EQ(std::string(e.what()), "plot fake.py failed (exit 3): the data cannot be read");
  }
}

TEST_F(Plot, AMissingScriptIsNamed) {
  EarlyPage plot("missing.py", {dir().string()});
  try {
    plot.Go();
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("plot script not found: " + dir().string() + "/missing.py"));
  }
}

}  // namespace
}  // namespace mrvs::io
