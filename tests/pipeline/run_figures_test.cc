// The run's two figures: drawn from its errors.csv and the linear counterpart's, with the switch and the
// rejection points where the summary's timing puts them.
#include "mrvs/pipeline/run_figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/test/svg_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::pipeline {
namespace {

using test::ReadFile;

// A folder of the running test's own (ctest runs the tests of this file in parallel processes), with the
// linear counterpart's folder in it.
std::string Dir() {
  const std::string dir = test::FreshDir();
  std::filesystem::create_directories(dir + "/linear");
  return dir;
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

// Elements `<name ...>` whose attribute `attr` is `value` ("" value: any element of that name).
size_t Count(const std::string& svg, const std::string& name, const std::string& attr = "",
             const std::string& value = "") {
  size_t n = 0;
  for (const std::string& e : test::SvgElements(svg, name))
    if (attr.empty() || test::SvgAttr(e, attr) == value) ++n;
  return n;
}

TEST(RunFigures, DrawsBothAxesOfTheRunAndTheLinearModel) {
  const std::string dir = Dir();
  WriteErrors(dir + "/errors.csv", 0.001);
  WriteErrors(dir + "/linear/errors.csv", 0.0005);
  DrawRunFigures(dir, dir + "/linear/errors.csv", Summary(true));
  const std::string whole = ReadFile(dir + "/errors.svg");
  EXPECT_NE(whole.find(">Position error, test &lt;scenario&gt; (multirate_feedforward_repetitive)</text>"),
            std::string::npos);
  // Two axes, each with the pipeline's line and the linear model's (dashed), and the switch.
  EXPECT_EQ(Count(whole, "polyline"), 4u);
  EXPECT_EQ(Count(whole, "polyline", "stroke-dasharray", "5,3"), 2u);
  EXPECT_EQ(Count(whole, "line", "stroke-dasharray", "1.5,2"), 2u) << "the switch, in both axes";
  EXPECT_NE(whole.find(">switch</text>"), std::string::npos);

  // The last base period, with markers at i Ty + nu_k Ty, k = 1, 2: t = 9.02, 9.04, ..., 10.00 (50 per
  // axis), on the pipeline's error (circles) and the linear model's (dots), and one of each in the legend.
  const std::string steady = ReadFile(dir + "/errors_steady.svg");
  EXPECT_EQ(Count(steady, "circle", "r", "4"), 2u * 50 + 1);
  EXPECT_EQ(Count(steady, "circle", "r", "1.8"), 2u * 50 + 1);
  EXPECT_NE(steady.find("(every Ty/2)"), std::string::npos);
  // The markers' x: on the time axis of the frame, which spans [9, 10] with 2 % margins.
  double fx = 0, fw = 0;
  for (const std::string& r : test::SvgElements(steady, "rect"))
    if (test::SvgAttr(r, "stroke") == "black" && test::SvgAttr(r, "fill") == "none") {
      fx = std::stod(test::SvgAttr(r, "x"));
      fw = std::stod(test::SvgAttr(r, "width"));
      break;
    }
  ASSERT_GT(fw, 0) << "no axes frame";
  std::vector<double> cx;
  for (const std::string& c : test::SvgElements(steady, "circle"))
    if (test::SvgAttr(c, "r") == "4" && test::SvgAttr(c, "fill") == "none")  // hollow: the run's markers
      cx.push_back(std::stod(test::SvgAttr(c, "cx")));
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
  EXPECT_EQ(ReadFile(dir + "/errors.svg").find("1.5,2"), std::string::npos);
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
