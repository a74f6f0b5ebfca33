// mrvs_analyze's control subcommands run for real on the paper scenarios: their files, the
// exact columns, and numbers checked against the library (an independent path: the library is called
// here directly, the app through its command line and files).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mrvs/arm/kinematics.h"
#include "mrvs/control/analysis.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/json.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/scenario/target.h"
#include "mrvs/test/svg_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs {
namespace {

const std::string kBin = std::string(MRVS_BINARY_DIR) + "/bin/mrvs_analyze";

struct Result {
  int rc = -1;
  std::string output;  // stdout and stderr
};

// Runs the app; its output goes to a log in a scratch folder of the test's own (ctest may run the tests
// in parallel).
Result RunApp(const std::string& args) {
  const std::string log = test::FreshDir("_log") + "/output.log";
  const int status = std::system((kBin + " " + args + " > " + log + " 2>&1").c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = test::ReadFile(log);
  return r;
}

// A folder for the app's files, not there yet (the app makes it), in a scratch folder of the test's own.
std::string OutDir(const std::string& name) { return test::FreshDir("_" + name) + "/" + name; }

// An SVG figure the app drew, and its axes' frames (black, unfilled rects).
std::string Figure(const std::string& path) {
  const std::string svg = test::ReadFile(path);
  EXPECT_EQ(svg.rfind("<svg ", 0), 0u) << path;
  return svg;
}

const auto Frames = test::SvgFrames;

size_t CountWith(const std::string& svg, const std::string& element, const std::string& attr, const std::string& v) {
  size_t n = 0;
  for (const std::string& e : test::SvgElements(svg, element)) n += test::SvgAttr(e, attr) == v;
  return n;
}

TEST(AnalyzeApp, Design) {
  const std::string out = OutDir("design");
  const Result r = RunApp("design --config config/paper_fig9_feedforward.yaml --out " + out);
  ASSERT_EQ(r.rc, 0) << r.output;
  const io::Json j = io::ReadJson(out + "/design.json");
  EXPECT_EQ(j.at("controller").get<std::string>(), "multirate_feedforward_repetitive");
  EXPECT_EQ(j.at("design").at("F_p").size(), 4u);
  EXPECT_EQ(j.at("design").at("lifted").at("A_tilde").size(), 2u);
  EXPECT_EQ(j.at("feedforward").at("switch_frame").get<int>(), 13);
  EXPECT_LT(j.at("closed_loop_spectral_radius").get<double>(), 1.0);
  // The same number as the library gives for the scenario.
  const scenario::Scenario s = scenario::LoadScenario("config/paper_fig9_feedforward.yaml");
  const control::ControllerDesign d = control::DesignController(s.plant, s.timing, s.controller);
  EXPECT_EQ(j.at("design").at("F_d").at(0).at(0).get<double>(), d.feedforward->c2.F_d(0, 0));
  // design.svg: a cross per closed-loop pole and a plus per disturbance mode (each also once in the legend).
  const std::string svg = Figure(out + "/design.svg");
  const size_t modes = 2 * j.at("design").at("disturbance_model").at("harmonics").size() +
                       (j.at("design").at("disturbance_model").at("constant").get<bool>() ? 1 : 0);
  EXPECT_EQ(CountWith(svg, "path", "stroke", "#1f77b4"), j.at("closed_loop_poles").size() + 1);
  EXPECT_EQ(CountWith(svg, "path", "stroke", "#d62728"), modes + 1);
  EXPECT_EQ(Frames(svg).size(), 1u);
}

TEST(AnalyzeApp, FrequencyResponseFig8) {
  const std::string out = OutDir("fig8");
  const Result r = RunApp("frequency-response --config config/paper_fig8.yaml --out " + out);
  ASSERT_EQ(r.rc, 0) << r.output;
  const io::CsvTable t = io::ReadCsv(out + "/frequency_response.csv");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"freq_hz", "S_feedback_db", "T_feedback_db", "S_feedforward_db",
                                                 "T_feedforward_db", "S_single_rate_db", "T_single_rate_db"}));
  ASSERT_EQ(t.rows.size(), 403u);  // 400 log-spaced points plus the harmonics 1, 3, 5 Hz
  EXPECT_DOUBLE_EQ(t.rows.front()[0], 0.05);
  EXPECT_DOUBLE_EQ(t.rows.back()[0], 12.5);  // the Nyquist frequency of Ty = 40 ms
  for (const auto& row : t.rows) {
    if (std::fabs(row[0] - std::round(row[0])) < 1e-12 && (row[0] == 1 || row[0] == 3 || row[0] == 5)) {
      EXPECT_LT(row[1], -200.0) << "feedback |S| at " << row[0] << " Hz: the internal model";
      EXPECT_GT(row[3], -10.0) << "feedforward (C2) has no internal model";
    }
    // S + T = 1: |T| <= 1 + |S| in linear units.
    for (int c : {1, 3, 5}) EXPECT_LE(std::pow(10.0, row[c + 1] / 20), 1.0 + std::pow(10.0, row[c] / 20) + 1e-9);
  }
  // frequency_response.svg: three axes, |S| and |T| of each over the whole grid.
  const std::string svg = Figure(out + "/frequency_response.svg");
  EXPECT_EQ(Frames(svg).size(), 3u);
  const auto lines = test::SvgElements(svg, "polyline");
  ASSERT_EQ(lines.size(), 6u);
  for (const auto& l : lines) EXPECT_EQ(test::SvgPoints(l).size(), t.rows.size());
}

TEST(AnalyzeApp, ErrorRatioFig10) {
  const std::string out = OutDir("fig10");
  const Result r = RunApp("error-ratio --config config/paper_fig10.yaml --out " + out);
  ASSERT_EQ(r.rc, 0) << r.output;
  const io::CsvTable t = io::ReadCsv(out + "/error_ratio.csv");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"k", "multirate", "single_rate"}));
  ASSERT_EQ(t.rows.size(), 12u);
  for (size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_EQ(t.rows[i][0], static_cast<double>(i + 1));
    EXPECT_LT(t.rows[i][1], t.rows[i][2]) << "k = " << i + 1;
  }
  // k = 7 against the library directly.
  const scenario::Scenario s = scenario::LoadScenario("config/paper_fig10.yaml");
  control::ControllerParams c = s.controller;
  c.harmonics = {7};
  auto ctrl = control::MakeController(control::DesignController(s.plant, s.timing, c));
  EXPECT_EQ(t.rows[6][1], control::ErrorRatio(s.plant, ctrl.get(), 7 * 2 * M_PI, 2.0, 7.0));
  // error_ratio.svg: both lines on a log axis spanning their values with 5 % margins (in decades).
  const std::string svg = Figure(out + "/error_ratio.svg");
  const auto frames = Frames(svg);
  ASSERT_EQ(frames.size(), 1u);
  const auto lines = test::SvgElements(svg, "polyline");
  ASSERT_EQ(lines.size(), 2u);
  double lo = 1e300, hi = 0;
  for (const auto& row : t.rows)
    for (int c : {1, 2}) lo = std::min(lo, row[c]), hi = std::max(hi, row[c]);
  const double l0 = std::log10(lo) - 0.05 * std::log10(hi / lo), l1 = std::log10(hi) + 0.05 * std::log10(hi / lo);
  for (int c : {1, 2}) {
    const auto p = test::SvgPoints(lines[static_cast<size_t>(c - 1)]);
    ASSERT_EQ(p.size(), t.rows.size());
    for (size_t i = 0; i < p.size(); ++i)  // 0.06 px: the document writes a tenth of a pixel
      EXPECT_NEAR(
          p[i].second,
          frames[0].y + frames[0].h - (std::log10(t.rows[i][static_cast<size_t>(c)]) - l0) / (l1 - l0) * frames[0].h,
          0.06)
          << "k = " << i + 1;
  }
}

TEST(AnalyzeApp, SimulateFig9) {
  for (const char* name : {"paper_fig9_feedback", "paper_fig9_feedforward", "paper_fig9_single_rate"}) {
    SCOPED_TRACE(name);
    const std::string out = OutDir(std::string("sim_") + name);
    const Result r = RunApp(std::string("simulate --config config/") + name + ".yaml --out " + out);
    ASSERT_EQ(r.rc, 0) << r.output;
    const io::CsvTable t = io::ReadCsv(out + "/errors.csv");
    EXPECT_EQ(t.columns, (std::vector<std::string>{"t_sec", "p_WO_x", "p_WO_y", "p_WC_x", "p_WC_y", "e_x", "e_y"}));
    ASSERT_EQ(t.rows.size(), 10001u);  // 10 s at the 1 ms arm period, both ends
    const auto& last = t.rows.back();
    EXPECT_DOUBLE_EQ(last[0], 10.0);
    EXPECT_NEAR(last[5], last[1] - last[3], 1e-15);  // e = p_WO - p_WC
    // t = 0: the camera at rest at the forward kinematics of the initial pose, the target where it starts.
    const scenario::Scenario s = scenario::LoadScenario(std::string("config/") + name + ".yaml");
    const Eigen::Vector2d p_WC0 =
        arm::ForwardKinematics(s.arm, Eigen::Vector2d(s.arm.initial_joint_rad[0], s.arm.initial_joint_rad[1]));
    const Eigen::Vector2d p_WO0 = scenario::TargetTrajectory(s.target).Position(0.0);
    EXPECT_NEAR(t.rows[0][3], p_WC0.x(), 1e-15);
    EXPECT_NEAR(t.rows[0][6], p_WO0.y() - p_WC0.y(), 1e-15);
    const io::Json j = io::ReadJson(out + "/summary.json");
    const double rms = j.at("errors").at("steady_rms_m").get<double>();
    // The sampled and the exact RMS describe the same error (1 ms samples of micrometre ripples): 1 %.
    EXPECT_NEAR(j.at("errors").at("steady_rms_sampled_m").get<double>() / rms, 1.0, 0.01);
    if (std::string(name) == "paper_fig9_single_rate") {
      EXPECT_GT(rms, 1e-4);
    } else {
      EXPECT_LT(rms, 2e-5);  // perfect rejection at Ty / 2 leaves micrometres between the points
    }
    // errors.svg: the whole run (both axes) and the last base period with a mark at each rejection point
    // (i + nu_k) Ty in [9, 10] s (and one in the legend).
    const std::string svg = Figure(out + "/errors.svg");
    EXPECT_EQ(Frames(svg).size(), 2u);
    EXPECT_EQ(test::SvgElements(svg, "polyline").size(), 3u);
    const size_t nu = j.at("timing").at("nu").size();
    EXPECT_EQ(CountWith(svg, "circle", "r", "4"), 25 * nu + 1 + 1) << "both ends of the window, and the legend";
  }
}

// arm-response draws its figure itself: four axes (gain and phase; every case's error against eq (26)),
// on logarithmic frequency axes from 0.1 Hz, with every case in the legend and the bound at 10 Hz.
TEST(AnalyzeApp, ArmResponseFigure) {
  const std::string out = OutDir("arm_response");
  const Result r = RunApp("arm-response --config config/default.yaml --out " + out);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("arm_response.svg"), std::string::npos) << r.output;
  const std::string svg = test::ReadFile(out + "/arm_response.svg");
  ASSERT_EQ(svg.rfind("<svg ", 0), 0u);
  size_t frames = 0;
  for (size_t at = svg.find("fill=\"none\" stroke=\"black\""); at != std::string::npos;
       at = svg.find("fill=\"none\" stroke=\"black\"", at + 1))
    ++frames;
  EXPECT_EQ(frames, 4u);
  for (const char* t : {">0.1</text>", ">1</text>", ">10</text>", ">frequency [Hz]</text>", ">gain [dB]</text>"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
  const io::CsvText cases = io::ReadCsvText(out + "/arm_response_cases.csv");
  for (const auto& row : cases.rows) EXPECT_NE(svg.find(">" + row[0] + "</text>"), std::string::npos) << row[0];
  EXPECT_NE(svg.find("stroke=\"red\" stroke-width=\"0.7\" stroke-dasharray"), std::string::npos) << "the bound";
}

TEST(AnalyzeApp, BadDesignIsOneLineAndExitCode2) {
  const Result r = RunApp(
      "design --config config/paper_fig9_feedforward.yaml --set controller.switch_time_sec=0.2 --out " + OutDir("bad"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.output,
            "mrvs_analyze: error: config/paper_fig9_feedforward.yaml: switch_time_sec = 0.2 is too early: "
            "the disturbance estimate latched at frame 5 is not converged, the 9 states of the full model are not "
            "observable from the 6 frames before it (prior error left 1 > 0.001); use a later switch time\n");
  // A `multirate` scenario needs no harmonics, but Fig. 8's repetitive designs do.
  const Result m = RunApp(
      "frequency-response --config config/paper_fig8.yaml --set controller.type=multirate --set "
      "controller.harmonics=[] --out " +
      OutDir("bad2"));
  EXPECT_EQ(m.rc, 2);
  EXPECT_EQ(m.output,
            "mrvs_analyze: error: config/paper_fig8.yaml: harmonics = [] must list at least one order for a "
            "repetitive controller\n");
}

}  // namespace
}  // namespace mrvs
