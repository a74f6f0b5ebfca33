// The resolved scenario (scenario.yaml in a run folder): every key with the value the run used, and
// `--config` on it loads the same values.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mrvs/common/format.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/test/test_util.h"

namespace mrvs::scenario {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

class Resolved : public test::ScratchDirTest {
 protected:
  Resolved() : ScratchDirTest("resolved_test") {}

  // Writes the resolved text of `s` (with a comment header, as scenario.yaml has) and loads it back.
  Scenario RoundTrip(const Scenario& s) {
    const std::string file = (dir_ / "scenario.yaml").string();
    std::ofstream(file) << ResolvedYaml(s, s.output.dir, "# a header of comments\n# command: mrvs_run ...\n");
    return LoadScenario(file);
  }
};

// Every value that decides what a run computes, compared field by field (an independent check of the
// round trip beside the text comparison).
void ExpectSameValues(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.duration_sec, b.duration_sec);
  EXPECT_EQ(a.plant.kp, b.plant.kp);
  EXPECT_EQ(a.plant.kd, b.plant.kd);
  EXPECT_EQ(a.plant.model, b.plant.model);
  EXPECT_EQ(a.controller.type, b.controller.type);
  EXPECT_EQ(a.controller.harmonics, b.controller.harmonics);
  EXPECT_EQ(a.controller.include_constant, b.controller.include_constant);
  EXPECT_EQ(a.controller.base_period_sec, b.controller.base_period_sec);
  EXPECT_EQ(a.controller.switch_time_sec, b.controller.switch_time_sec);
  EXPECT_EQ(a.controller.regulator_poles_rad_per_sec, b.controller.regulator_poles_rad_per_sec);
  EXPECT_EQ(a.controller.observer_poles_rad_per_sec, b.controller.observer_poles_rad_per_sec);
  EXPECT_EQ(a.controller.estimator_poles_rad_per_sec, b.controller.estimator_poles_rad_per_sec);
  EXPECT_EQ(a.timing.output_period_sec, b.timing.output_period_sec);
  EXPECT_EQ(a.timing.input_period_sec, b.timing.input_period_sec);
  EXPECT_EQ(a.timing.arm_period_sec, b.timing.arm_period_sec);
  EXPECT_EQ(a.timing.measurement_delay_sec, b.timing.measurement_delay_sec);
  EXPECT_EQ(a.timing.mu, b.timing.mu);
  EXPECT_EQ(a.timing.nu, b.timing.nu);
  EXPECT_EQ(a.arm.link_lengths_m, b.arm.link_lengths_m);
  EXPECT_EQ(a.arm.inertias_kgm2, b.arm.inertias_kgm2);
  EXPECT_EQ(a.arm.initial_joint_rad, b.arm.initial_joint_rad);
  EXPECT_EQ(a.arm.workspace_kp, b.arm.workspace_kp);
  EXPECT_EQ(a.arm.dob_cutoff_rad_per_sec, b.arm.dob_cutoff_rad_per_sec);
  EXPECT_EQ(a.camera.width_px, b.camera.width_px);
  EXPECT_EQ(a.camera.focal_px, b.camera.focal_px);
  EXPECT_EQ(a.camera.principal_point_px, b.camera.principal_point_px);
  EXPECT_EQ(a.camera.noise_stddev, b.camera.noise_stddev);
  EXPECT_EQ(a.camera.supersampling, b.camera.supersampling);
  EXPECT_EQ(a.feature.backend, b.feature.backend);
  EXPECT_EQ(a.feature.threshold, b.feature.threshold);
  EXPECT_EQ(a.target.type, b.target.type);
  EXPECT_EQ(a.target.center_m, b.target.center_m);
  EXPECT_EQ(a.target.period_sec, b.target.period_sec);
  EXPECT_EQ(a.target.radius_m, b.target.radius_m);
  EXPECT_EQ(a.target.amplitude_m, b.target.amplitude_m);
  EXPECT_EQ(a.target.order, b.target.order);
  ASSERT_EQ(a.target.terms.size(), b.target.terms.size());
  for (size_t i = 0; i < a.target.terms.size(); ++i) {
    EXPECT_EQ(a.target.terms[i].k, b.target.terms[i].k);
    EXPECT_EQ(a.target.terms[i].amplitude_m, b.target.terms[i].amplitude_m);
    EXPECT_EQ(a.target.terms[i].phase_rad, b.target.terms[i].phase_rad);
  }
  EXPECT_EQ(a.faults.drop_frames, b.faults.drop_frames);
  EXPECT_EQ(a.faults.drop_every, b.faults.drop_every);
  EXPECT_EQ(a.pipeline.arm_state_period_sec, b.pipeline.arm_state_period_sec);
  EXPECT_EQ(a.analysis.error_ratio_orders, b.analysis.error_ratio_orders);
  EXPECT_EQ(a.output.dir, b.output.dir);
  EXPECT_EQ(a.output.video, b.output.video);
  EXPECT_EQ(a.output.plots, b.output.plots);
  EXPECT_EQ(a.output.linear, b.output.linear);
}

TEST_F(Resolved, EveryShippedScenarioReadsBackToTheSameValues) {
  int n = 0;
  for (const auto& e : fs::directory_iterator("config")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const Scenario s = LoadScenario(e.path().string());
    const Scenario back = RoundTrip(s);
    ExpectSameValues(s, back);
    EXPECT_EQ(back.resolved_yaml, s.resolved_yaml);  // a fixed point: nothing left to resolve
    EXPECT_EQ(back.resolved_hash, s.resolved_hash);
    ++n;
  }
  EXPECT_GE(n, 6);
}

TEST_F(Resolved, OverridesAndEveryTargetTypeReadBack) {
  const std::vector<std::vector<std::string>> cases = {
      {"seed=7", "camera.noise_stddev=2.5", "timing.measurement_delay_sec=0.013", "faults.drop_frames=[3, 9]"},
      {"target={type: sine, center_m: [0.18, 0.4], period_sec: 1, order: 3, amplitude_m: [0.05, 0.0], "
       "phase_rad: [0.1, 0.2]}"},
      {"target={type: harmonics, center_m: [0.18, 0.4], period_sec: 1, terms: [{k: 1, amplitude_m: [0.05, 0.02]}, "
       "{k: 3, amplitude_m: [0.01, 0.0], phase_rad: [0.5, 0.0]}]}"},
      {"timing.mu=[0.2, 0.5, 0.7]", "timing.nu=[0.4]", "feature.backend=visp_dot2", "output.video=false"},
      {"controller.type=single_rate", "controller.harmonics=[]", "timing.input_period_sec=0.04"},
  };
  for (const auto& sets : cases) {
    SCOPED_TRACE(::testing::PrintToString(sets));
    const Scenario s = LoadScenario("config/default.yaml", sets);
    const Scenario back = RoundTrip(s);
    ExpectSameValues(s, back);
    EXPECT_EQ(back.resolved_yaml, s.resolved_yaml);
  }
  // A value that no decimal text of fewer than 17 digits gives: it must come back exactly.
  const Scenario s = LoadScenario("config/default.yaml", {"camera.depth_m=1.0000000000000002"});
  EXPECT_EQ(RoundTrip(s).camera.depth_m, 1.0000000000000002);
}

TEST_F(Resolved, IsWrittenFromTheStructs) {
  // Values changed in the structs after loading, not through any file or override: scenario.yaml says
  // what the structs hold, and loads back to it.
  Scenario s = LoadScenario("config/default.yaml");
  s.seed = 12;
  s.camera.noise_stddev = 3.25;
  s.camera.principal_point_px = {321.5, 239.25};
  s.controller.type = control::ControllerType::kMultirateFeedbackRepetitive;
  s.controller.harmonics = {1, 2};
  s.feature.backend = vision::FeatureBackend::kVispDot2;
  s.arm.dob_enabled = false;
  s.target.type = TargetType::kHarmonics;
  s.target.terms = {HarmonicTerm{2, {0.01, 0.02}, {0.25, 0.0}}};
  s.faults.drop_frames = {4, 8};
  s.output.video = false;
  const Scenario back = RoundTrip(s);
  ExpectSameValues(s, back);
  EXPECT_EQ(back.arm.dob_enabled, false);
  EXPECT_EQ(back.feature.backend, vision::FeatureBackend::kVispDot2);
  const std::string text = ResolvedYaml(s, s.output.dir);
  EXPECT_THAT(text, HasSubstr("\n  type: \"multirate_feedback_repetitive\"\n"));
  EXPECT_THAT(text, HasSubstr("\n  terms:\n    - k: 2\n      amplitude_m: [0.01, 0.02]\n      phase_rad: [0.25, 0]\n"));
  // Only the chosen motion's keys: a harmonics target has no radius.
  EXPECT_THAT(text, Not(HasSubstr("\n  radius_m:")));
}

TEST_F(Resolved, EveryKeyWrittenIsAKeyTheLoaderReads) {
  // Each leaf of scenario.yaml given again as an override with its own value: the loader knows the key
  // and the scenario stays the same one.
  const Scenario s = LoadScenario("config/paper_fig9_feedforward.yaml");
  const YAML::Node tree = YAML::Load(s.resolved_yaml);
  int leaves = 0;
  for (const auto& section : tree) {
    const std::string key = section.first.Scalar();
    auto check = [&](const std::string& path, const YAML::Node& value) {
      SCOPED_TRACE(path);
      YAML::Emitter e;
      e << YAML::Flow << value;
      EXPECT_EQ(LoadScenario("config/paper_fig9_feedforward.yaml", {path + "=" + e.c_str()}).resolved_yaml,
                s.resolved_yaml);
      ++leaves;
    };
    if (!section.second.IsMap()) {
      check(key, section.second);
      continue;
    }
    for (const auto& leaf : section.second) check(key + "." + leaf.first.Scalar(), leaf.second);
  }
  EXPECT_GE(leaves, 70);  // every section but target.terms
}

TEST_F(Resolved, HoldsEveryKeyWithItsDefault) {
  const Scenario s = LoadScenario("config/default.yaml");
  // Keys that config/default.yaml does not set, with the defaults of the structs and of the loader.
  const std::string file = "config/default.yaml";
  const std::string text = test::ReadFile(file);
  ASSERT_THAT(text, Not(HasSubstr("blur_sigma_px")));
  ASSERT_THAT(text, Not(HasSubstr("arm_state_period_sec")));
  EXPECT_THAT(s.resolved_yaml,
              HasSubstr("\n  blur_sigma_px: " + FormatDouble(vision::CameraParams{}.blur_sigma_px) + "\n"));
  // Derived defaults: arm states every Tu, the Fig. 10 orders below the Nyquist order, out/<name>.
  EXPECT_THAT(s.resolved_yaml, HasSubstr("\n  arm_state_period_sec: 0.01\n"));
  EXPECT_THAT(s.resolved_yaml, HasSubstr("\n  error_ratio_orders: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]\n"));
  EXPECT_THAT(s.resolved_yaml, HasSubstr("\n  dir: \"out/default\"\n"));
  EXPECT_THAT(s.resolved_yaml, HasSubstr("\n  linear: true\n"));
}

TEST_F(Resolved, StringsThatLookLikeOtherValuesStayStrings) {
  // A name that YAML would read as null or a number unless quoted.
  for (const std::string name : {"null", "1.5", "true", "0x10", "1e3"}) {
    SCOPED_TRACE(name);
    const Scenario s = LoadScenario("config/default.yaml", {"name=\"" + name + "\""});
    EXPECT_EQ(RoundTrip(s).name, name);
  }
}

TEST_F(Resolved, TheHashCoversWhatTheRunComputesNotWhereItGoes) {
  const Scenario s = LoadScenario("config/default.yaml");
  // A default written out is the same scenario; another folder is the same scenario.
  EXPECT_EQ(LoadScenario("config/default.yaml", {"camera.blur_sigma_px=0"}).resolved_hash, s.resolved_hash);
  EXPECT_EQ(LoadScenario("config/default.yaml", {"pipeline.arm_state_period_sec=0.01"}).resolved_hash, s.resolved_hash);
  EXPECT_EQ(LoadScenario("config/default.yaml", {"output.dir=/tmp/elsewhere"}).resolved_hash, s.resolved_hash);
  // Any value that changes the run changes it.
  for (const std::string set : {"seed=2", "camera.blur_sigma_px=0.5", "output.video=false", "duration_sec=5"})
    EXPECT_NE(LoadScenario("config/default.yaml", {set}).resolved_hash, s.resolved_hash) << set;
  // The folder scenario.yaml names is the one given; its hash is the scenario's.
  EXPECT_THAT(ResolvedYaml(s, "/data/run 1"), HasSubstr("\n  dir: \"/data/run 1\"\n"));
  EXPECT_EQ(LoadScenario("config/default.yaml", {"output.dir=/data/run 1"}).resolved_hash, s.resolved_hash);
}

}  // namespace
}  // namespace mrvs::scenario
