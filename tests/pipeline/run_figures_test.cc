// The run's two figures: drawn from its errors.csv and the linear counterpart's, with the switch and the
// rejection points where the summary's timing puts them.
#include "mrvs/pipeline/run_figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "mrvs/common/error.h"

namespace mrvs::pipeline {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Dir() {
  const auto dir = std::filesystem::temp_directory_path() / "mrvs_run_figures_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "linear");
  return dir.string();
}

// 10 s at 1 ms: e = a sin(2 pi 3 t) + a decaying transient.
void WriteErrors(const std::string& path, double a) {
  std::ofstream out(path);
  out << "t_sec,p_WO_x,e_x,e_y\n";
  for (int i = 0; i <= 10000; ++i) {
    const double t = 0.001 * i;
    out << t << ",0," << a * std::sin(6 * M_PI * t) + 0.05 * std::exp(-5 * t) << "," << a * std::cos(6 * M_PI * t)
        << "\n";
  }
}

summary::RunSummary Summary(bool with_switch) {
  summary::RunSummary s;
  s.scenario = "test <scenario>";
  summary::LoopFigures loop;
  loop.controller = "multirate_feedforward_repetitive";
  loop.timing.output_period_sec = 0.04;
  loop.timing.base_period_sec = 1.0;
  loop.timing.M = 2;
  loop.timing.nu = {0.5, 1.0};
  summary::ErrorMetrics e;
  e.switch_instant_sec = with_switch ? 0.52 : -1;
  loop.errors = e;
  s.loop = loop;
  return s;
}

size_t Count(const std::string& text, const std::regex& re) {
  return static_cast<size_t>(std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

TEST(RunFigures, DrawsBothAxesOfTheRunAndTheLinearModel) {
  const std::string dir = Dir();
  WriteErrors(dir + "/errors.csv", 0.001);
  WriteErrors(dir + "/linear/errors.csv", 0.0005);
  DrawRunFigures(dir, dir + "/linear/errors.csv", Summary(true));
  const std::string whole = Slurp(dir + "/errors.svg");
  EXPECT_NE(whole.find(">Position error, test &lt;scenario&gt; (multirate_feedforward_repetitive)</text>"),
            std::string::npos);
  // Two axes, each with the pipeline's line and the linear model's (dashed), and the switch.
  EXPECT_EQ(Count(whole, std::regex("<polyline ")), 4u);
  EXPECT_EQ(Count(whole, std::regex("<polyline [^>]*stroke-dasharray")), 2u);
  EXPECT_EQ(Count(whole, std::regex("stroke-dasharray=\"1.5,2\"")), 2u) << "the switch, in both axes";
  EXPECT_NE(whole.find(">switch</text>"), std::string::npos);

  // The last base period, with markers at i Ty + nu_k Ty, k = 1, 2: t = 9.02, 9.04, ..., 10.00 (50 per
  // axis), on the pipeline's error (circles) and the linear model's (dots), and one of each in the legend.
  const std::string steady = Slurp(dir + "/errors_steady.svg");
  EXPECT_EQ(Count(steady, std::regex("<circle [^>]*r=\"4\"")), 2u * 50 + 1);
  EXPECT_EQ(Count(steady, std::regex("<circle [^>]*r=\"1.8\"")), 2u * 50 + 1);
  EXPECT_NE(steady.find("(every Ty/2)"), std::string::npos);
  // The markers' x: on the time axis of the frame, which spans [9, 10] with 2 % margins.
  const std::regex frame_re(
      R"re(<rect x="([-0-9.]+)" y="[-0-9.]+" width="([-0-9.]+)" height="[-0-9.]+" fill="none" stroke="black")re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(steady, m, frame_re));
  const double fx = std::stod(m[1]), fw = std::stod(m[2]);
  const std::regex circle(R"re(<circle cx="([-0-9.]+)" cy="[-0-9.]+" r="4"/>)re");
  std::vector<double> cx;
  for (std::sregex_iterator it(steady.begin(), steady.end(), circle), end; it != end; ++it)
    cx.push_back(std::stod((*it)[1]));
  ASSERT_GE(cx.size(), 50u);
  for (int k = 0; k < 50; ++k) {
    const double t = 9.0 + 0.02 * (k + 1);
    EXPECT_NEAR(cx[static_cast<size_t>(k)], fx + (t - 8.98) / 1.04 * fw, 0.06) << "marker " << k;
  }
}

TEST(RunFigures, NoSwitchNoSwitchLine) {
  const std::string dir = Dir();
  WriteErrors(dir + "/errors.csv", 0.001);
  WriteErrors(dir + "/linear/errors.csv", 0.0005);
  DrawRunFigures(dir, dir + "/linear/errors.csv", Summary(false));
  EXPECT_EQ(Slurp(dir + "/errors.svg").find("1.5,2"), std::string::npos);
}

TEST(RunFigures, AMissingFileIsNamed) {
  const std::string dir = Dir();
  WriteErrors(dir + "/errors.csv", 0.001);
  try {
    DrawRunFigures(dir, dir + "/linear/errors.csv", Summary(false));
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/linear/errors.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mrvs::pipeline
