// mrvs_compare's overlays: the rejection points of a timing, and the figures' lines and marks for two runs
// (read back from the SVG): one line per run and axis, the steady window's marks at i Ty + nu_k Ty, each
// run's switch as a dotted line in its colour.
#include "mrvs/summary/compare_figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "mrvs/test/svg_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::summary {
namespace {

TEST(RejectionPoints, AreEveryNuKTyInsideTheWindow) {
  SummaryTiming t;
  t.output_period_sec = 0.04;
  t.nu = {0.5, 1.0};
  const std::vector<double> p = RejectionPoints(t, 9.0, 10.0);
  ASSERT_EQ(p.size(), 51u) << "every 20 ms from 9.00 to 10.00 s, both ends";
  for (size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], 9.0 + 0.02 * static_cast<double>(i), 1e-9);
  t.nu = {};  // single rate: every Ty
  const std::vector<double> q = RejectionPoints(t, 9.01, 9.2);
  ASSERT_EQ(q.size(), 5u);
  EXPECT_NEAR(q.front(), 9.04, 1e-9);
  EXPECT_NEAR(q.back(), 9.2, 1e-9);
}

class CompareFigures : public test::ScratchDirTest {
 protected:
  CompareFigures() : ScratchDirTest("compare_figures") {}
};

ComparedRun FakeRun(const std::string& label, const std::vector<double>& nu, double switch_at) {
  ComparedRun r;
  r.label = label;
  LoopFigures loop;
  loop.controller = label + "_controller";
  loop.timing.output_period_sec = 0.04;
  loop.timing.base_period_sec = 1.0;
  loop.timing.nu = nu;
  loop.timing.M = static_cast<int>(nu.size());
  ErrorMetrics e;
  e.switch_instant_sec = switch_at;
  loop.errors = e;
  r.summary.loop = loop;
  for (int i = 0; i <= 3000; ++i) {
    const double t = 0.001 * i;
    r.errors.t_sec.push_back(t);
    r.errors.e_x.push_back(1e-3 * std::sin(2 * M_PI * t));
    r.errors.e_y.push_back(2e-3 * std::cos(2 * M_PI * t));
  }
  return r;
}

TEST_F(CompareFigures, EachRunHasItsLinesItsMarksAndItsSwitch) {
  const std::string out = dir().string();
  DrawCompareFigures(out, {FakeRun("a", {0.5, 1.0}, 0.52), FakeRun("b", {1.0}, -1)}, "a vs b");
  const std::string whole = test::ReadFile(out + "/compare_errors.svg");
  EXPECT_EQ(test::SvgElements(whole, "polyline").size(), 4u);
  int switch_lines = 0;
  for (const std::string& l : test::SvgElements(whole, "line"))
    if (test::SvgAttr(l, "stroke-dasharray") == "1.5,2") {
      EXPECT_EQ(test::SvgAttr(l, "stroke"), "#1f77b4") << "in the colour of run a, the only one that switches";
      ++switch_lines;
    }
  EXPECT_EQ(switch_lines, 2) << "on both axes";
  EXPECT_NE(whole.find(">switch (a)</text>"), std::string::npos);
  EXPECT_NE(whole.find(">a (a_controller)</text>"), std::string::npos);
  const std::string steady = test::ReadFile(out + "/compare_steady.svg");
  EXPECT_NE(steady.find("last base period T0 = 1 s): a vs b"), std::string::npos);
  // [2, 3] s: run a every 20 ms (51 marks), run b every 40 ms (26), on both axes; 2 legend marks.
  EXPECT_EQ(test::SvgElements(steady, "circle").size(), 2u * (51u + 26u) + 2u);
  for (const auto& p : test::SvgElements(steady, "polyline")) EXPECT_EQ(test::SvgPoints(p).size(), 1001u);
}

TEST_F(CompareFigures, ARunWithoutSamplesIsNamed) {
  ComparedRun empty = FakeRun("empty", {1.0}, -1);
  empty.errors = ErrorSamples{};
  EXPECT_EQ(test::ErrorOf<RunError>([&] {
              DrawCompareFigures(dir().string(), {FakeRun("a", {1.0}, -1), empty}, "x");
            }),
            "the run empty has no error samples to plot");
}

}  // namespace
}  // namespace mrvs::summary
