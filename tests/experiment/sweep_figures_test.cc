// A sweep's figures: one per numeric swept key and metric, a line per value of the other keys at the mean
// of the seeds with their min-max band, read back from the SVG and mapped to data through the axes' frame
// (computed here from the rows, independently of the plotter); stale figures removed; Fig. 10's lines.
#include "mrvs/experiment/sweep_figures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "mrvs/test/svg_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::experiment {
namespace {

namespace fs = std::filesystem;

using test::ReadFile;

// Each test in a folder of its own (ctest runs the tests of this file in parallel processes).
class SweepFigures : public test::ScratchDirTest {
 protected:
  SweepFigures() : ScratchDirTest("sweep_figures") {}
  std::string Dir() const { return dir().string(); }
};

// steady_rms_m of a point: depends on the noise, the controller and (a little) the seed.
double Rms(double noise, const std::string& type, int seed) {
  return (type == "single_rate" ? 2e-3 : 1e-4) * (1.0 + 0.5 * noise) * (1.0 + 0.05 * seed);
}

SweepFigureInput Input() {
  SweepFigureInput in;
  in.swept_keys = {"camera.noise_stddev", "controller.type", "seed"};
  in.metrics = {"steady_rms_m", "error_ratio_pipeline", "realtime_factor"};
  for (const double noise : {0.0, 2.0, 4.0})
    for (const std::string type : {"multirate_feedback_repetitive", "single_rate"})
      for (const int seed : {1, 2, 3}) {
        SweepFigureRow r;
        r.values = {{"camera.noise_stddev", noise == 0   ? "0"
                                            : noise == 2 ? "2"
                                                         : "4"},
                    {"controller.type", type},
                    {"seed", std::to_string(seed)}};
        r.metrics = {{"steady_rms_m", Rms(noise, type, seed)},
                     {"error_ratio_pipeline", type == "single_rate" ? 0.5 : 1e-3 * (1 + noise)},
                     {"realtime_factor", 12.0}};
        in.rows.push_back(r);
      }
  return in;
}

test::SvgFrame AxesFrame(const std::string& svg) {
  const auto frames = test::SvgFrames(svg);
  if (frames.empty()) ADD_FAILURE() << "no axes frame";
  return frames.empty() ? test::SvgFrame{} : frames.front();
}

TEST_F(SweepFigures, EachLineIsTheMeanOfTheSeedsWithTheirBand) {
  const std::string dir = Dir();
  const std::vector<std::string> written = DrawSweepFigures(dir, Input(), {});
  ASSERT_EQ(written.size(), 2u) << "realtime_factor is not a metric worth a plot";
  EXPECT_EQ(written[0], dir + "/steady_rms_m_vs_camera_noise_stddev.svg");
  const std::string svg = ReadFile(written[0]);
  EXPECT_NE(svg.find("steady-state RMS error [mm] against camera.noise_stddev (mean of the seeds, band: min to max)"),
            std::string::npos);
  for (const char* label :
       {">controller.type=multirate_feedback_repetitive</text>", ">controller.type=single_rate</text>"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  // Positive values over a factor 30 (0.1 mm to 6.3 mm): a logarithmic axis, its decades labelled.
  EXPECT_NE(svg.find(">0.1</text>"), std::string::npos);
  EXPECT_NE(svg.find(">1</text>"), std::string::npos);
  const auto lines = test::SvgElements(svg, "polyline");
  const auto bands = test::SvgElements(svg, "polygon");
  ASSERT_EQ(lines.size(), 2u);
  ASSERT_EQ(bands.size(), 2u);
  // The y axis: log10 of [min, max] over every seed's value (the bands), with 5 % margins.
  double lo = 1e9, hi = 0;
  for (const double n : {0.0, 2.0, 4.0})
    for (const std::string t : {"multirate_feedback_repetitive", "single_rate"})
      for (const int seed : {1, 2, 3}) {
        lo = std::min(lo, 1e3 * Rms(n, t, seed));
        hi = std::max(hi, 1e3 * Rms(n, t, seed));
      }
  const double l0 = std::log10(lo) - 0.05 * std::log10(hi / lo), l1 = std::log10(hi) + 0.05 * std::log10(hi / lo);
  const double x0 = -0.02 * 4, x1 = 4 + 0.02 * 4;
  const test::SvgFrame fr = AxesFrame(svg);
  const auto y_px = [&](double mm) { return fr.y + fr.h - (std::log10(mm) - l0) / (l1 - l0) * fr.h; };
  const std::string types[] = {"multirate_feedback_repetitive", "single_rate"};  // the lines' order: by name
  for (size_t l = 0; l < 2; ++l) {
    const auto p = test::SvgPoints(lines[l]);
    const auto b = test::SvgPoints(bands[l]);
    ASSERT_EQ(p.size(), 3u);
    ASSERT_EQ(b.size(), 6u);
    for (size_t i = 0; i < 3; ++i) {
      const double noise = 2.0 * static_cast<double>(i);
      const double mean = 1e3 * (Rms(noise, types[l], 1) + Rms(noise, types[l], 2) + Rms(noise, types[l], 3)) / 3;
      // 0.06 px: the document writes a tenth of a pixel.
      EXPECT_NEAR(p[i].first, fr.x + (noise - x0) / (x1 - x0) * fr.w, 0.06);
      EXPECT_NEAR(p[i].second, y_px(mean), 0.06) << types[l] << " " << noise;
      EXPECT_NEAR(b[i].second, y_px(1e3 * Rms(noise, types[l], 3)), 0.06) << "the band's top: the largest seed";
      EXPECT_NEAR(b[5 - i].second, y_px(1e3 * Rms(noise, types[l], 1)), 0.06) << "its bottom: the smallest";
    }
  }
  // E_R is always on a log axis.
  const std::string er = ReadFile(written[1]);
  EXPECT_EQ(written[1], dir + "/error_ratio_pipeline_vs_camera_noise_stddev.svg");
  EXPECT_NE(er.find(">0.001</text>"), std::string::npos);
}

TEST_F(SweepFigures, StaleFiguresGoAndOthersStay) {
  const std::string dir = Dir();
  for (const char* f : {"steady_rms_m_vs_seed.png", "old_vs_key.svg", "fig10_pipeline.png", "notes.png", "a.svg"})
    std::ofstream(dir + "/" + f) << "x";
  DrawSweepFigures(dir, Input(), {});
  for (const char* f : {"steady_rms_m_vs_seed.png", "old_vs_key.svg", "fig10_pipeline.png"})
    EXPECT_FALSE(fs::exists(dir + "/" + f)) << f;
  for (const char* f : {"notes.png", "a.svg"}) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
}

// A key with one value, or with values that are not numbers, has no figure against it; zip keys go together:
// only the first numeric one of them is an x axis, and the others never split its lines.
TEST_F(SweepFigures, OnlyNumericKeysAreAxesAndZipKeysGoTogether) {
  const std::string dir = Dir();
  SweepFigureInput in;
  in.swept_keys = {"timing.measurement_delay_sec", "controller.estimator_poles_rad_per_sec", "controller.type"};
  in.zip_keys = {"timing.measurement_delay_sec", "controller.estimator_poles_rad_per_sec"};
  in.metrics = {"steady_rms_m"};
  for (int i = 0; i < 3; ++i) {
    SweepFigureRow r;
    r.values = {{"timing.measurement_delay_sec", std::to_string(0.01 * i)},
                {"controller.estimator_poles_rad_per_sec", "[-" + std::to_string(80 + i) + "]"},
                {"controller.type", "single_rate"}};
    r.metrics = {{"steady_rms_m", 1e-3 * (1 + i)}};
    in.rows.push_back(r);
  }
  const auto written = DrawSweepFigures(dir, in, {});
  ASSERT_EQ(written.size(), 1u);
  EXPECT_EQ(written[0], dir + "/steady_rms_m_vs_timing_measurement_delay_sec.svg");
  const std::string svg = ReadFile(written[0]);
  EXPECT_EQ(test::SvgElements(svg, "polyline").size(), 1u) << "one line: controller.type=single_rate";
  EXPECT_NE(svg.find(">controller.type=single_rate</text>"), std::string::npos);
  EXPECT_EQ(svg.find("estimator_poles"), std::string::npos) << "a zip partner splits nothing";
  EXPECT_EQ(test::SvgElements(svg, "polygon").size(), 0u) << "no seeds, no band";
}

TEST_F(SweepFigures, Fig10HasBothControllersBesideTheLinearModelAndTheFloor) {
  const std::string dir = Dir();
  SweepFigureInput in;
  in.swept_keys = {"target.order", "controller.type"};
  std::vector<Fig10Point> fig10;
  for (int k = 1; k <= 4; ++k) {
    fig10.push_back({static_cast<double>(k), 1e-4 * k, 2e-4 * k, 0.3, 0.35});
    for (const char* type : {"multirate_feedback_repetitive", "single_rate"}) {
      SweepFigureRow r;
      r.values = {{"target.order", std::to_string(k)}, {"controller.type", type}};
      r.metrics = {{"error_ratio_floor", 1e-3}};
      in.rows.push_back(r);
    }
  }
  const auto written = DrawSweepFigures(dir, in, fig10);
  ASSERT_FALSE(written.empty());
  EXPECT_EQ(written.back(), dir + "/fig10_pipeline.svg");
  const std::string svg = ReadFile(written.back());
  const auto lines = test::SvgElements(svg, "polyline");
  ASSERT_EQ(lines.size(), 3u) << "the two linear models and the floor";
  EXPECT_EQ(test::SvgAttr(lines[1], "stroke-dasharray"), "5,3") << "single rate, exact linear model: dashed";
  EXPECT_EQ(test::SvgAttr(lines[2], "stroke-dasharray"), "1.5,2.5") << "the floor: dotted";
  EXPECT_EQ(test::SvgElements(svg, "circle").size(), 8u + 2u) << "the pipeline's 2 x 4 points, and 2 in the legend";
  for (const char* label : {">multirate, pipeline</text>", ">single rate, exact linear model</text>",
                            ">floor of the feature error (its RMS / the target's)</text>"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
}

}  // namespace
}  // namespace mrvs::experiment
