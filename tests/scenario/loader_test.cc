#include "mrvs/scenario/loader.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

#include <cmath>

namespace mrvs::scenario {
namespace {

const std::string kDefault = "config/default.yaml";

// The error text of loading the default scenario with overrides ("" when it loads).
std::string ErrorWith(std::vector<std::string> sets, const std::string& file = kDefault) {
  try {
    LoadScenario(file, sets);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

TEST(Loader, EveryConfigFileLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("config")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_EQ(ErrorWith({}, e.path().string()), "");
    ++n;
  }
  EXPECT_GE(n, 4);
}

TEST(Loader, DefaultScenarioValues) {
  const Scenario s = LoadScenario(kDefault);
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.timing.N(), 4);
  EXPECT_EQ(s.controller.type, control::ControllerType::kMultirateFeedforwardRepetitive);
  EXPECT_EQ(s.controller.harmonics, (std::vector<int>{1, 3, 5}));
  EXPECT_EQ(s.output.dir, "out/default");
  // Fig. 10 orders default to every k below the Nyquist order T0 / (2 Ty) = 12.5.
  EXPECT_EQ(s.analysis.error_ratio_orders, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
  EXPECT_EQ(s.resolved_hash.size(), 16u);
  // The hash follows the resolved scenario: an override changes it, the same override does not.
  EXPECT_NE(LoadScenario(kDefault, {"seed=2"}).resolved_hash, s.resolved_hash);
  EXPECT_EQ(LoadScenario(kDefault, {"seed=2"}).resolved_hash, LoadScenario(kDefault, {"seed=2"}).resolved_hash);
}

TEST(Loader, OverridesApplyAndAreValidatedLikeTheFile) {
  const Scenario s = LoadScenario(kDefault, {"timing.measurement_delay_sec=0.01", "feature.backend=visp_dot2",
                                             "controller.harmonics=[1, 2]"});
  EXPECT_EQ(s.timing.measurement_delay_sec, 0.01);
  EXPECT_EQ(s.feature.backend, vision::FeatureBackend::kVispDot2);
  EXPECT_EQ(s.controller.harmonics, (std::vector<int>{1, 2}));
  EXPECT_EQ(ErrorWith({"feature.backend=sift"}),
            "config/default.yaml: feature.backend = sift must be one of: opencv, visp_dot2");
}

struct RuleCase {
  std::vector<std::string> sets;
  std::string error;
};

class Rules : public testing::TestWithParam<RuleCase> {};

std::string RuleName(const testing::TestParamInfo<RuleCase>& info) { return "rule" + std::to_string(info.index); }

TEST_P(Rules, ExactMessage) { EXPECT_EQ(ErrorWith(GetParam().sets), "config/default.yaml: " + GetParam().error); }

INSTANTIATE_TEST_SUITE_P(
    Loader, Rules,
    testing::Values(
        // Periods positive.
        RuleCase{{"timing.output_period_sec=0"}, "timing.output_period_sec = 0 must be positive"},
        RuleCase{{"timing.input_period_sec=-0.01"}, "timing.input_period_sec = -0.01 must be positive"},
        RuleCase{{"timing.arm_period_sec=0"}, "timing.arm_period_sec = 0 must be positive"},
        // Tu divides Ty; the arm period divides Tu.
        RuleCase{{"timing.input_period_sec=0.015"},
                 "timing.input_period_sec = 0.015 must divide timing.output_period_sec = 0.04"},
        RuleCase{{"timing.input_period_sec=0.08"},
                 "timing.input_period_sec = 0.08 must divide timing.output_period_sec = 0.04"},
        RuleCase{{"timing.arm_period_sec=0.003"},
                 "timing.arm_period_sec = 0.003 must divide timing.input_period_sec = 0.01"},
        // N a multiple of n = 2 for multirate controllers (single rate has N = 1 by design).
        RuleCase{{"timing.input_period_sec=0.04/3"}, "timing.input_period_sec = 0.04/3 must be a number"},
        RuleCase{{"timing.output_period_sec=0.03"},
                 "timing.input_period_sec = 0.01 gives N = output_period_sec / input_period_sec = 3, which must be a "
                 "multiple of the plant order n = 2 (M = N / n) for a multirate controller"},
        // 0 <= Td <= Ty.
        RuleCase{{"timing.measurement_delay_sec=-0.001"},
                 "timing.measurement_delay_sec = -0.001 must lie in [0, timing.output_period_sec = 0.04]"},
        RuleCase{{"timing.measurement_delay_sec=0.05"},
                 "timing.measurement_delay_sec = 0.05 must lie in [0, timing.output_period_sec = 0.04]"},
        // Non-uniform timings.
        RuleCase{{"timing.mu=[0.25, 0.5]"},
                 "timing.mu = [0.25, 0.5] must list 3 fractions of the output period (or be empty for uniform)"},
        RuleCase{{"timing.mu=[0.5, 0.25, 0.75]"}, "timing.mu = [0.5, 0.25, 0.75] must be strictly increasing inside (0, 1)"},
        RuleCase{{"timing.nu=[1.0]"}, "timing.nu = [1.0] must be strictly increasing inside (0, 1)"},
        // Harmonics: positive integers below the Nyquist order of Ty.
        RuleCase{{"controller.harmonics=[1, 0]"}, "controller.harmonics = [1, 0] must hold positive integers"},
        RuleCase{{"controller.harmonics=[1, 1.5]"}, "controller.harmonics = [1, 1.5] must be a list of integers"},
        RuleCase{{"controller.harmonics=[3, 3]"}, "controller.harmonics = [3, 3] must not repeat an order"},
        RuleCase{{"controller.harmonics=[1, 13]"},
                 "controller.harmonics = [1, 13] must lie below the Nyquist order of timing.output_period_sec: "
                 "k < base_period_sec / (2 Ty) = 12.5 (k = 13)"},
        RuleCase{{"controller.harmonics=[]"},
                 "controller.harmonics = [] must list at least one order for a repetitive controller"},
        // The switch time lies inside the run.
        RuleCase{{"controller.switch_time_sec=10"},
                 "controller.switch_time_sec = 10 must lie inside the run [0, duration_sec = 10.0)"},
        RuleCase{{"controller.switch_time_sec=-1"},
                 "controller.switch_time_sec = -1 must lie inside the run [0, duration_sec = 10.0)"},
        // The principal point lies inside the image.
        RuleCase{{"camera.principal_point_px=[700, 240]"},
                 "camera.principal_point_px = [700, 240] must lie inside the image [0, 640] x [0, 480]"},
        // Enumerations, required keys, unknown keys, types.
        RuleCase{{"controller.type=pid"},
                 "controller.type = pid must be one of: single_rate, multirate, multirate_feedback_repetitive, "
                 "multirate_feedforward_repetitive"},
        RuleCase{{"target.type=square"}, "target.type = square must be one of: circle, harmonics, sine"},
        RuleCase{{"plant.kp=~"}, "plant.kp is required (missing)"},
        RuleCase{{"plant=~"}, "plant is required (missing section)"},
        RuleCase{{"plant.gain=1"}, "plant.gain is not a known key (known: kd, kp, model)"},
        RuleCase{{"extra=1"},
                 "extra is not a known key (known: analysis, arm, camera, controller, duration_sec, faults, feature, "
                 "name, output, pipeline, plant, seed, target, timing)"},
        RuleCase{{"plant.kd=fast"}, "plant.kd = fast must be a number"},
        RuleCase{{"output.video=yes"}, "output.video = yes must be true or false"},
        RuleCase{{"output.camera_video_width_px=8"},
                 "output.camera_video_width_px = 8 must be 0 (the camera's width) or lie in [16, 4096]"},
        RuleCase{{"duration_sec=10.01"},
                 "duration_sec = 10.01 must be a whole number of frames of timing.output_period_sec = 0.04"},
        RuleCase{{"controller.regulator_poles_rad_per_sec=[-10, 5]"},
                 "controller.regulator_poles_rad_per_sec = [-10, 5] must hold negative (stable) continuous-time "
                 "poles [rad/s]"},
        RuleCase{{"camera.focal_px=0"}, "camera.focal_px = 0 must be positive"},
        RuleCase{{"feature.threshold=300"}, "feature.threshold = 300 must be -1 (Otsu) or a grey level in [1, 254]"},
        RuleCase{{"arm.masses_kg=[5, 0]"}, "arm.masses_kg = [5, 0] must hold two positive values"},
        RuleCase{{"arm.initial_joint_rad=[0.3, 0.01]"},
                 "arm.initial_joint_rad = [0.3, 0.01] is too close to a singular pose: |det J| / (l1 l2) = |sin q2| "
                 "= 0.009999833334166664 < arm.min_manipulability = 0.05"},
        RuleCase{{"analysis.error_ratio_orders=[1, 12, 13]"},
                 "analysis.error_ratio_orders = [1, 12, 13] must lie below the Nyquist order of "
                 "timing.output_period_sec: k < base_period_sec / (2 Ty) = 12.5 (k = 13)"},
        RuleCase{{"name=a b"},
                 "name = a b must use only letters, digits, '_', '-' and '.' (it names the output folder)"}),
    RuleName);

TEST(Loader, TargetPathMustStayInReach) {
  // Reach with |sin q2| >= 0.05: |p| = sqrt(l1^2 + l2^2 +- 2 l1 l2 cos q2), cos q2 = sqrt(1 - 0.05^2).
  const double c = std::sqrt(1 - 0.05 * 0.05), l1 = 0.4, l2 = 0.3;
  const double r_max = std::sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * c);
  const double r_min = std::sqrt(l1 * l1 + l2 * l2 - 2 * l1 * l2 * c);
  // Circle centre (0.9, 0.2), radius 0.1: at t = 0 the target is at (1.0, 0.2).
  EXPECT_EQ(ErrorWith({"target.center_m=[0.9, 0.2]"}),
            "config/default.yaml: target path leaves the arm's well-conditioned reach: |p_WO| = " +
                FormatDouble(std::hypot(1.0, 0.2)) + " m at t = 0 s, reach is [" + FormatDouble(r_min) + ", " +
                FormatDouble(r_max) + "] m (arm.link_lengths_m, arm.min_manipulability)");
  EXPECT_EQ(ErrorWith({"target.center_m=[0.0, 0.0]", "target.radius_m=0.05"}).substr(0, 76),
            "config/default.yaml: target path leaves the arm's well-conditioned reach: |p");
}

TEST(Loader, SingleRateAllowsAnyN) {
  // N = 5 is no multiple of n = 2, but the single-rate controller holds its input for all of Ty.
  EXPECT_EQ(ErrorWith({"controller.type=single_rate", "timing.output_period_sec=0.05"}), "");
}

TEST(Loader, SyntaxErrorReportsFileLineColumn) {
  const auto path = std::filesystem::temp_directory_path() / "mrvs_syntax_test.yaml";
  std::ofstream(path) << "name: x\nplant:\n  kp: [1, 2\n";
  const std::string e = ErrorWith({}, path.string());
  EXPECT_EQ(e.rfind(path.string() + ":4:1: YAML syntax error: ", 0), 0u) << e;
  EXPECT_EQ(ErrorWith({}, "config/none.yaml"), "config/none.yaml: cannot open the scenario file");
}

TEST(Loader, HashIsFnv1a) {
  // FNV-1a 64 reference values.
  EXPECT_EQ(HashText(""), "cbf29ce484222325");
  EXPECT_EQ(HashText("a"), "af63dc4c8601ec8c");
}

}  // namespace
}  // namespace mrvs::scenario
