#include "mrvs/scenario/loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/control/run_timing.h"
#include "mrvs/test/scenario_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::scenario {
namespace {

const std::string kDefault = "config/default.yaml";

// The error text of loading the default scenario with overrides ("" when it loads).
std::string ErrorWith(const std::vector<std::string>& sets, const std::string& file = kDefault) {
  return test::ScenarioError(sets, file);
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

TEST(Loader, ArmStatesOnTheBusEveryInputPeriodByDefault) {
  EXPECT_EQ(LoadScenario(kDefault).pipeline.arm_state_period_sec, 0.01);  // Tu of the file
  EXPECT_EQ(LoadScenario(kDefault, {"timing.input_period_sec=0.02"}).pipeline.arm_state_period_sec, 0.02);
  EXPECT_EQ(LoadScenario(kDefault, {"pipeline.arm_state_period_sec=0.001"}).pipeline.arm_state_period_sec, 0.001);
  EXPECT_EQ(LoadScenario(kDefault, {"pipeline.arm_state_period_sec=0"}).pipeline.arm_state_period_sec, 0.0);
  EXPECT_EQ(ErrorWith({"pipeline.arm_state_period_sec=0.0015"}),
            "config/default.yaml: pipeline.arm_state_period_sec = 0.0015 must be 0 (none) or a whole multiple of "
            "timing.arm_period_sec = 0.001");
}

TEST(Loader, DefaultScenarioValues) {
  const Scenario s = LoadScenario(kDefault);
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(control::RunTiming::Frame(s.timing, s.controller.type).N, 4);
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
  const Scenario s = LoadScenario(
      kDefault, {"timing.measurement_delay_sec=0.01", "feature.backend=visp_dot2", "controller.harmonics=[1, 2]"});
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
// gtest prints a case as its overrides (not as the bytes of the struct).
void PrintTo(const RuleCase& c, std::ostream* os) { *os << ::testing::PrintToString(c.sets); }

class Rules : public testing::TestWithParam<RuleCase> {};

// The test's name says which override it tries: "plant_kp_800_3" for {"plant.kp=800"}, the 4th case.
std::string RuleName(const testing::TestParamInfo<RuleCase>& info) {
  std::string name;
  for (const auto& set : info.param.sets) name += (name.empty() ? "" : "_") + set;
  std::string out;
  for (char c : name.substr(0, 60)) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return (out.empty() ? std::string("none") : out) + "_" + std::to_string(info.index);
}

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
                 "timing.input_period_sec = 0.015 must divide output_period_sec = 0.04"},
        RuleCase{{"timing.input_period_sec=0.08"},
                 "timing.input_period_sec = 0.08 must divide output_period_sec = 0.04"},
        RuleCase{{"timing.arm_period_sec=0.003"}, "timing.arm_period_sec = 0.003 must divide input_period_sec = 0.01"},
        // N a multiple of n = 2 for multirate controllers (single rate has N = 1 by design).
        RuleCase{{"timing.input_period_sec=0.04/3"}, "timing.input_period_sec = 0.04/3 must be a number"},
        RuleCase{{"timing.output_period_sec=0.03"},
                 "timing.input_period_sec = 0.01 gives N = output_period_sec / input_period_sec = 3, which must be a "
                 "multiple of the plant order n = 2 (M = N / n) for a multirate controller"},
        // 0 <= Td <= Ty.
        RuleCase{{"timing.measurement_delay_sec=-0.001"},
                 "timing.measurement_delay_sec = -0.001 must lie in [0, output_period_sec = 0.04]"},
        RuleCase{{"timing.measurement_delay_sec=0.05"},
                 "timing.measurement_delay_sec = 0.05 must lie in [0, output_period_sec = 0.04]"},
        // Non-uniform timings.
        RuleCase{{"timing.mu=[0.25, 0.5]"},
                 "timing.mu = [0.25, 0.5] must list 3 fractions of the output period (or be empty for uniform)"},
        RuleCase{{"timing.mu=[0.5, 0.25, 0.75]"},
                 "timing.mu = [0.5, 0.25, 0.75] must be strictly increasing inside (0, 1)"},
        RuleCase{{"timing.nu=[1.0]"}, "timing.nu = [1.0] must be strictly increasing inside (0, 1)"},
        // Harmonics: positive integers below the Nyquist order of Ty.
        RuleCase{{"controller.harmonics=[1, 0]"}, "controller.harmonics = [1, 0] must hold positive integers"},
        RuleCase{{"controller.harmonics=[1, 1.5]"}, "controller.harmonics = [1, 1.5] must be a list of integers"},
        RuleCase{{"controller.harmonics=[3, 3]"}, "controller.harmonics = [3, 3] must not repeat an order"},
        RuleCase{{"controller.harmonics=[1, 13]"},
                 "controller.harmonics = [1, 13] must lie below the Nyquist order of the output period Ty = 0.04 s: "
                 "k < base_period_sec / (2 Ty) = 12.5 (k = 13)"},
        RuleCase{{"controller.harmonics=[]"},
                 "controller.harmonics = [] must list at least one order for a repetitive controller"},
        // The switch time lies inside the run.
        RuleCase{{"controller.switch_time_sec=10"},
                 "controller.switch_time_sec = 10 must lie inside the run [0, duration_sec = 10.0)"},
        RuleCase{{"controller.switch_time_sec=-1"}, "controller.switch_time_sec = -1 must be non-negative"},
        // The principal point lies inside the image.
        RuleCase{{"camera.principal_point_px=[700, 240]"},
                 "camera.principal_point_px = [700, 240] must lie inside the image [0, 640] x [0, 480]"},
        // Enumerations, required keys, unknown keys, types.
        RuleCase{{"controller.type=pid"},
                 "controller.type = pid must be one of: single_rate, multirate, multirate_feedback_repetitive, "
                 "multirate_feedforward_repetitive"},
        RuleCase{{"target.type=square"}, "target.type = square must be one of: circle, harmonics, sine"},
        RuleCase{{"plant.kp=~"}, "plant.kp is required (missing)"},
        RuleCase{{"plant.kp=800"},
                 "plant.kp = 800 must equal both values of arm.workspace_kp = [900, 900]: the visual controller is "
                 "designed on the arm's workspace loop (eq. (26))"},
        RuleCase{{"arm.workspace_kd=[60, 70]"},
                 "plant.kd = 60.0 must equal both values of arm.workspace_kd = [60, 70]: the visual controller is "
                 "designed on the arm's workspace loop (eq. (26))"},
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
        RuleCase{{"controller.observer_poles_rad_per_sec=[]"},
                 "controller.observer_poles_rad_per_sec = [] must list at least one pole"},
        RuleCase{{"plant.model=pid"}, "plant.model = pid must be one of: continuous, sampled_inner_loop"},
        RuleCase{{"camera.focal_px=0"}, "camera.focal_px = 0 must be positive"},
        RuleCase{{"feature.threshold=300"}, "feature.threshold = 300 must be -1 (Otsu) or a grey level in [1, 254]"},
        RuleCase{{"arm.masses_kg=[5, 0]"}, "arm.masses_kg = [5, 0] must hold two positive values"},
        // A key left at its default that another value breaks: its value is the default's.
        RuleCase{{"arm.link_lengths_m=[0.1, 0.1]"},
                 "arm.com_m = [0.2, 0.15] must lie on the links (0 <= com_m <= link_lengths_m)"},
        RuleCase{{"arm.initial_joint_rad=[0.3, 0.01]"},
                 "arm.initial_joint_rad = [0.3, 0.01] is too close to a singular pose: |det J| / (l1 l2) = |sin q2| "
                 "= 0.009999833334166664 < arm.min_manipulability = 0.05"},
        RuleCase{{"analysis.error_ratio_orders=[1, 12, 13]"},
                 "analysis.error_ratio_orders = [1, 12, 13] must lie below the Nyquist order of "
                 "timing.output_period_sec: k < base_period_sec / (2 Ty) = 12.5 (k = 13)"},
        RuleCase{{"name=a b"},
                 "name = a b must use only letters, digits, '_', '-' and '.' (it names the output folder)"}),
    RuleName);

// "[1, 2, ..., n]" as --set text.
std::string Sequence(int n, int first = 1) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + std::to_string(first + i);
  return s + "]";
}

// n harmonic terms of 1 mm each, as --set text.
std::string Terms(int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i)
    s += std::string(i ? ", " : "") + "{k: " + std::to_string(i + 1) + ", amplitude_m: [0.001, 0]}";
  return s + "]";
}

// The list as a message shows it: whole entries up to 60 characters, then "...".
std::string Shown(const std::string& list) {
  const YAML::Node node = YAML::Load(list);
  return NodeText(node);
}

// Limits on every value whose consequence (memory, time, an int count, a file name) would be unbounded.
INSTANTIATE_TEST_SUITE_P(
    Limits, Rules,
    testing::Values(
        // The run's length, and the frame and arm-step counts (ints in the pipeline) far below INT32_MAX.
        RuleCase{{"duration_sec=1e9"}, "duration_sec = 1e9 must be at most 3600"},
        RuleCase{{"duration_sec=3600", "timing.arm_period_sec=0.0001"},
                 "duration_sec = 3600 gives duration_sec / timing.arm_period_sec = 36000000 arm steps, more than the "
                 "limit of 10000000"},
        RuleCase{{"duration_sec=1", "timing.output_period_sec=1e-10", "timing.input_period_sec=1e-10",
                  "timing.arm_period_sec=1e-10", "controller.type=single_rate"},
                 "duration_sec = 1 gives duration_sec / timing.arm_period_sec = 10000000000 arm steps, more than the "
                 "limit of 10000000"},
        RuleCase{
            {"timing.arm_period_sec=1e-9"},
            "timing.arm_period_sec = 1e-9 gives output_period_sec / arm_period_sec = 40000000 arm steps per frame, "
            "more than the limit of 10000000"},
        RuleCase{{"timing.input_period_sec=0.0004", "timing.arm_period_sec=0.0004"},
                 "timing.input_period_sec = 0.0004 gives N = output_period_sec / input_period_sec = 100, more than the "
                 "limit of 50"},
        RuleCase{{"timing.input_period_sec=1e-300", "timing.arm_period_sec=1e-300"},
                 "timing.input_period_sec = 1e-300 gives N = output_period_sec / input_period_sec = 4e+298, more than "
                 "the limit of 50"},
        RuleCase{{"timing.mu=" + Sequence(1000)},
                 "timing.mu = " + Shown(Sequence(1000)) +
                     " must list 3 fractions of the output period (or be empty for uniform)"},
        // The base period, and the Nyquist order that bounds the default Fig. 10 orders.
        RuleCase{{"controller.base_period_sec=1e12"}, "controller.base_period_sec = 1e12 must be at most 60"},
        RuleCase{{"controller.base_period_sec=60", "timing.output_period_sec=0.02"},
                 "controller.base_period_sec = 60 gives the Nyquist order base_period_sec / (2 "
                 "timing.output_period_sec) = 1500, more than the limit of 1000"},
        RuleCase{{"controller.base_period_sec=~", "timing.output_period_sec=0.0004", "timing.input_period_sec=0.0002",
                  "timing.arm_period_sec=0.0001"},
                 "controller.base_period_sec = 1 gives the Nyquist order base_period_sec / (2 "
                 "timing.output_period_sec) = 1250, more than the limit of 1000"},
        // List lengths.
        RuleCase{{"controller.harmonics=" + Sequence(51)},
                 "controller.harmonics = " + Shown(Sequence(51)) + " must list at most 50 entries (it lists 51)"},
        RuleCase{{"controller.observer_poles_rad_per_sec=" + Sequence(1001, -2000)},
                 "controller.observer_poles_rad_per_sec = " + Shown(Sequence(1001, -2000)) +
                     " must list at most 1000 entries (it lists 1001)"},
        RuleCase{{"target.type=harmonics", "target.radius_m=~", "target.terms=" + Terms(101)},
                 "target.terms = " + Shown(Terms(101)) + " must list at most 100 entries (it lists 101)"},
        RuleCase{
            {"faults.drop_frames=" + Sequence(10001, 0)},
            "faults.drop_frames = " + Shown(Sequence(10001, 0)) + " must list at most 10000 entries (it lists 10001)"},
        RuleCase{{"faults.drop_frames=[3, 250]"},
                 "faults.drop_frames = [3, 250] must hold frame indices below the number of frames duration_sec / "
                 "timing.output_period_sec = 250"},
        RuleCase{{"analysis.error_ratio_orders=" + Sequence(1001)},
                 "analysis.error_ratio_orders = " + Shown(Sequence(1001)) +
                     " must list at most 1000 entries (it lists 1001)"},
        // The length of one error-ratio run, and t_s.
        RuleCase{{"analysis.settle_time_sec=1e9"}, "analysis.settle_time_sec = 1e9 must be at most 3600"},
        RuleCase{
            {"controller.base_period_sec=60", "timing.input_period_sec=0.002", "analysis.error_ratio_orders=[1, 700]"},
            "analysis.error_ratio_orders = [1, 700] needs (analysis.settle_time_sec + k "
            "controller.base_period_sec) / timing.input_period_sec = 21001000 input periods of simulation for k "
            "= 700, more than the limit of 10000000"},
        RuleCase{{"controller.base_period_sec=60", "timing.input_period_sec=0.002"},
                 "analysis.error_ratio_orders = " + Shown(Sequence(749)) +
                     " needs (analysis.settle_time_sec + k controller.base_period_sec) / timing.input_period_sec = "
                     "22471000 input periods of simulation for k = 749, more than the limit of 10000000"},
        RuleCase{{"analysis.frequency_points=100001"}, "analysis.frequency_points = 100001 must lie in [2, 100000]"},
        // Names and folders.
        RuleCase{{"name=" + std::string(101, 'a')},
                 "name = " + std::string(60, 'a') +
                     "... (101 characters) must be at most 100 characters long (it names the output folder)"},
        RuleCase{{"name=" + std::string(100000, 'a')},
                 "name = " + std::string(60, 'a') +
                     "... (100000 characters) must be at most 100 characters long (it names the output folder)"},
        RuleCase{{"output.dir=" + std::string(1025, 'd')},
                 "output.dir = " + std::string(60, 'd') + "... (1025 characters) must be at most 1024 characters long"},
        RuleCase{{"output.dir=out/" + std::string(256, 'd')},
                 "output.dir = out/" + std::string(56, 'd') +
                     "... (260 characters) must not hold a folder name longer than 255 characters"},
        // Images.
        RuleCase{{"camera.width_px=4097"}, "camera.width_px = 4097 must lie in [16, 4096]"},
        RuleCase{{"camera.height_px=100000"}, "camera.height_px = 100000 must lie in [16, 4096]"},
        RuleCase{{"camera.supersampling=9"}, "camera.supersampling = 9 must lie in [1, 8]"},
        RuleCase{{"output.camera_video_width_px=4097"},
                 "output.camera_video_width_px = 4097 must be 0 (the camera's width) or lie in [16, 4096]"}),
    RuleName);

TEST(Loader, TheSwitchTimeBindsOnlyTheFeedforwardController) {
  // The default t0 = 0.5 s lies after the end of a 0.2 s run: refused for the controller that switches,
  // unused (and accepted) for the others.
  for (const char* type : {"single_rate", "multirate", "multirate_feedback_repetitive"}) {
    const Scenario s =
        LoadScenario("config/default.yaml", {std::string("controller.type=") + type, "duration_sec=0.2"});
    EXPECT_EQ(s.duration_sec, 0.2) << type;
  }
  EXPECT_THROW(LoadScenario("config/default.yaml", {"duration_sec=0.2"}), UserError);
}

TEST(Loader, LimitsLeaveRoomAboveTheShippedScenarios) {
  // Each value at its limit loads.
  EXPECT_EQ(ErrorWith({"duration_sec=3600"}), "");
  EXPECT_EQ(ErrorWith({"duration_sec=1000", "timing.arm_period_sec=0.0001"}), "");               // 10^7 arm steps
  EXPECT_EQ(ErrorWith({"timing.input_period_sec=0.0008", "timing.arm_period_sec=0.0008"}), "");  // N = 50
  EXPECT_EQ(ErrorWith({"controller.base_period_sec=60"}), "");  // Nyquist order 750, default orders up to 749
  EXPECT_EQ(ErrorWith({"controller.base_period_sec=40", "timing.output_period_sec=0.02"}), "");  // Nyquist order 1000
  EXPECT_EQ(ErrorWith({"controller.base_period_sec=60", "controller.harmonics=" + Sequence(50)}), "");
  EXPECT_EQ(ErrorWith({"name=" + std::string(100, 'a')}), "");
  EXPECT_EQ(ErrorWith({"faults.drop_frames=[0, 249]"}), "");
  EXPECT_EQ(ErrorWith({"analysis.settle_time_sec=3600"}), "");
  EXPECT_EQ(ErrorWith({"output.dir=out/" + std::string(255, 'd')}), "");
  EXPECT_EQ(ErrorWith({"target.type=harmonics", "target.radius_m=~", "target.center_m=[0.1, 0.4]",
                       "target.terms=" + Terms(100)}),
            "");
}

// Scenario files written by a test, removed at the end.
class ScenarioFile : public test::ScratchDirTest {
 protected:
  ScenarioFile() : ScratchDirTest("loader_test") {}
  static std::string Default() { return test::ReadFile(kDefault); }
};

TEST_F(ScenarioFile, DuplicateKeysAreRefusedWithBothLines) {
  // The default scenario with its plant section given twice, and a key repeated inside it.
  std::string text = Default() + "plant:\n  kp: 1\n";
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  const std::string twice = Write("twice.yaml", text);
  EXPECT_EQ(ErrorWith({}, twice),
            twice + ":" + std::to_string(lines - 1) + ":1: duplicate key plant (first given at line 8, column 1)");
  const std::string kp = Write("kp.yaml", "name: x\nplant:\n  kp: 900\n  kp: -5\n");
  EXPECT_EQ(ErrorWith({}, kp), kp + ":4:3: duplicate key plant.kp (first given at line 3, column 3)");
  // An override cannot hide the repeat: it changes the first entry, the file keeps both.
  EXPECT_EQ(ErrorWith({"plant.kp=5"}, kp), kp + ":4:3: duplicate key plant.kp (first given at line 3, column 3)");
}

TEST_F(ScenarioFile, NonScalarKeyIsRefusedWithLineAndColumn) {
  const std::string path = Write("key.yaml", "? [a, b]\n: 1\n");
  EXPECT_EQ(ErrorWith({}, path), path + ":1:3: key [a, b] at the top level must be a scalar");
}

TEST_F(ScenarioFile, OverridePathThroughAValueIsRefused) {
  EXPECT_EQ(ErrorWith({"plant.kp.x=1"}),
            "config/default.yaml: --set plant.kp.x=1: plant.kp = 900.0 must be a map of keys to set plant.kp.x");
  EXPECT_EQ(ErrorWith({"plant.kp.=900"}), "--set plant.kp.=900: the key path 'plant.kp.' ends with a dot");
  const std::string list = Write("list.yaml", "- 1\n- 2\n");
  EXPECT_EQ(ErrorWith({"a.b=1"}, list), list + ": --set a.b=1: the scenario must be a map of keys, not [1, 2]");
  EXPECT_EQ(ErrorWith({}, list), list + ": the scenario must be a map of keys, not [1, 2]");
}

TEST_F(ScenarioFile, BigInputsAreRefusedQuickly) {
  // Over the size limit: refused before it is parsed.
  const std::string big = Write("big.yaml", Default() + "# " + std::string(1 << 20, 'x') + "\n");
  const long long size = static_cast<long long>(std::filesystem::file_size(big));
  EXPECT_EQ(ErrorWith({}, big), big + ": the scenario file has " + std::to_string(size) +
                                    " bytes, more than the limit of 1048576 bytes (1 MiB)");
  // Just under it: a 300,000-entry drop list, and 80,000 unknown keys. Parsing 1 MiB takes about
  // 1 s in a release build; 30 s leaves room for sanitizers and a busy machine.
  std::string drops = Default() + "faults:\n  drop_frames: [0";
  while (drops.size() < (1 << 20) - 8) drops += ", 0";
  const std::string drop_path = Write("drops.yaml", drops + "]\n");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string drop_error = ErrorWith({}, drop_path);
  EXPECT_EQ(drop_error.rfind(drop_path + ": faults.drop_frames = [0, 0, 0, ", 0), 0u) << drop_error;
  EXPECT_THAT(drop_error, ::testing::HasSubstr(", ... must list at most 10000 entries (it lists "));
  std::string keys = Default();
  for (int i = 0; keys.size() < (1 << 20) - 16; ++i) keys += "k" + std::to_string(i) + ": 1\n";
  const std::string key_path = Write("keys.yaml", keys);
  const std::string key_error = ErrorWith({}, key_path);
  EXPECT_EQ(key_error.rfind(key_path + ": k0 is not a known key (known: ", 0), 0u) << key_error;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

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

TEST(Loader, UnsoundArmLoopNamesTheSection) {
  // The arm's own design check (arm/simulator.h) words its fields as the arm does; the loader says where.
  const std::string e = ErrorWith({"arm.nominal_inertia_scale=9"});
  EXPECT_EQ(e.rfind("config/default.yaml: arm: the arm's digital loop is unstable at initial_joint_rad: ", 0), 0u) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("nominal_inertia_scale"));
}

TEST(Loader, SingleRateAllowsAnyN) {
  // N = 5 is no multiple of n = 2, but the single-rate controller holds its input for all of Ty.
  EXPECT_EQ(ErrorWith({"controller.type=single_rate", "timing.output_period_sec=0.05"}), "");
}

TEST(Loader, SyntaxErrorReportsFileLineColumn) {
  const std::string path = test::FreshDir() + "/syntax.yaml";
  std::ofstream(path) << "name: x\nplant:\n  kp: [1, 2\n";
  const std::string e = ErrorWith({}, path);
  EXPECT_EQ(e.rfind(path + ":4:1: YAML syntax error: ", 0), 0u) << e;
  EXPECT_EQ(ErrorWith({}, "config/none.yaml"),
            "config/none.yaml: cannot open the scenario file: No such file or directory");
}

TEST(Loader, HashIsFnv1a) {
  // FNV-1a 64 reference values.
  EXPECT_EQ(HashText(""), "cbf29ce484222325");
  EXPECT_EQ(HashText("a"), "af63dc4c8601ec8c");
}

}  // namespace
}  // namespace mrvs::scenario
