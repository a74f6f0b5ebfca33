// The arm's parameters: each rule of ArmParams::IsValid, in the struct's own words; the arm section of the
// scenario (defaults, the keys this module added, bad parameters rejected with one clear line naming file,
// key, value and rule); every config file's arm passes the design check.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/test/scenario_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::arm {
namespace {

std::string ErrorWith(const std::vector<std::string>& sets) { return test::ScenarioError(sets); }

TEST(ArmParams, EachRuleNamesItsField) {
  EXPECT_EQ(test::BrokenRule(ArmParams{}), "");
  const auto with = [](auto change) {
    ArmParams p;
    change(p);
    return test::BrokenRule(p);
  };
  EXPECT_EQ(with([](ArmParams& p) {
              p.link_lengths_m = {0.4, -0.3};
            }),
            "link_lengths_m = [0.4, -0.3] must hold two positive values");
  EXPECT_EQ(with([](ArmParams& p) { p.masses_kg = {0.0, 3.0}; }), "masses_kg = [0, 3] must hold two positive values");
  EXPECT_EQ(with([](ArmParams& p) {
              p.com_m = {-0.1, 0.15};
            }),
            "com_m = [-0.1, 0.15] must hold two non-negative values");
  EXPECT_EQ(with([](ArmParams& p) {
              p.com_m = {0.2, 0.31};
            }),
            "com_m = [0.2, 0.31] must lie on the links (0 <= com_m <= link_lengths_m)");
  EXPECT_EQ(with([](ArmParams& p) { p.com_m = {0.4, 0.3}; }), "");  // at the link ends
  EXPECT_EQ(with([](ArmParams& p) {
              p.inertias_kgm2 = {0.0667, -1.0};
            }),
            "inertias_kgm2 = [0.0667, -1] must hold two non-negative values");
  EXPECT_EQ(with([](ArmParams& p) {
              p.rotor_inertias_kgm2 = {-0.05, 0.02};
            }),
            "rotor_inertias_kgm2 = [-0.05, 0.02] must hold two non-negative values");
  EXPECT_EQ(with([](ArmParams& p) { p.payload_kg = -1.0; }), "payload_kg = -1 must be non-negative");
  EXPECT_EQ(with([](ArmParams& p) {
              p.viscous_friction_nms = {-0.5, 0.0};
            }),
            "viscous_friction_nms = [-0.5, 0] must hold two non-negative values");
  EXPECT_EQ(with([](ArmParams& p) {
              p.coulomb_friction_nm = {0.0, -2.0};
            }),
            "coulomb_friction_nm = [0, -2] must hold two non-negative values");
  EXPECT_EQ(with([](ArmParams& p) { p.coulomb_smoothing_rad_per_sec = 0.0; }),
            "coulomb_smoothing_rad_per_sec = 0 must be positive");
  EXPECT_EQ(with([](ArmParams& p) { p.nominal_inertia_scale = 0.05; }),
            "nominal_inertia_scale = 0.05 must lie in [0.1, 10]");
  EXPECT_EQ(with([](ArmParams& p) { p.nominal_inertia_scale = 11.0; }),
            "nominal_inertia_scale = 11 must lie in [0.1, 10]");
  EXPECT_EQ(with([](ArmParams& p) { p.dob_cutoff_rad_per_sec = -300.0; }),
            "dob_cutoff_rad_per_sec = -300 must be positive");
  EXPECT_EQ(with([](ArmParams& p) {
              p.workspace_kp = {900.0, 0.0};
            }),
            "workspace_kp = [900, 0] must hold two positive values");
  EXPECT_EQ(with([](ArmParams& p) {
              p.workspace_kd = {-60.0, 60.0};
            }),
            "workspace_kd = [-60, 60] must hold two positive values");
  EXPECT_EQ(with([](ArmParams& p) {
              p.torque_limit_nm = {100.0, 0.0};
            }),
            "torque_limit_nm = [100, 0] must hold two positive values");
  EXPECT_EQ(with([](ArmParams& p) { p.min_manipulability = 1.5; }), "min_manipulability = 1.5 must lie in [0, 1]");
  EXPECT_EQ(with([](ArmParams& p) { p.integrator_substeps = 0; }), "integrator_substeps = 0 must lie in [1, 1000]");
  EXPECT_EQ(with([](ArmParams& p) { p.integrator_substeps = ArmParams::kMaxIntegratorSubsteps; }), "");
  EXPECT_EQ(with([](ArmParams& p) { p.integrator_substeps = 1001; }),
            "integrator_substeps = 1001 must lie in [1, 1000]");
  // A near-singular start is the scenario's rule, not the arm's: the simulator takes it (simulator_test.cc).
  EXPECT_EQ(with([](ArmParams& p) { p.initial_joint_rad = {0.3, 0.02}; }), "");
}

TEST(ArmParams, DefaultScenarioArm) {
  const scenario::Scenario s = scenario::LoadScenario("config/default.yaml");
  EXPECT_EQ(s.arm.workspace_kp, (std::array<double, 2>{900.0, 900.0}));  // Kp of Fig. 6
  EXPECT_EQ(s.arm.workspace_kd, (std::array<double, 2>{60.0, 60.0}));    // Kd of Fig. 6
  EXPECT_EQ(s.arm.integrator_substeps, 1);
  EXPECT_DOUBLE_EQ(s.arm.coulomb_smoothing_rad_per_sec, 0.01);
  const scenario::Scenario t = scenario::LoadScenario(
      "config/default.yaml", {"arm.integrator_substeps=4", "arm.coulomb_smoothing_rad_per_sec=0.05"});
  EXPECT_EQ(t.arm.integrator_substeps, 4);
  EXPECT_DOUBLE_EQ(t.arm.coulomb_smoothing_rad_per_sec, 0.05);
}

TEST(ArmParams, BadValuesAreRejectedWithTheRule) {
  const std::string f = "config/default.yaml: ";
  EXPECT_EQ(ErrorWith({"arm.integrator_substeps=0"}), f + "arm.integrator_substeps = 0 must lie in [1, 1000]");
  EXPECT_EQ(ErrorWith({"arm.integrator_substeps=1.5"}), f + "arm.integrator_substeps = 1.5 must be an integer");
  EXPECT_EQ(ErrorWith({"arm.coulomb_smoothing_rad_per_sec=0"}),
            f + "arm.coulomb_smoothing_rad_per_sec = 0 must be positive");
  EXPECT_EQ(ErrorWith({"arm.link_lengths_m=[0.4, -0.3]"}),
            f + "arm.link_lengths_m = [0.4, -0.3] must hold two positive values");
  EXPECT_EQ(ErrorWith({"arm.com_m=[0.5, 0.1]"}),
            f + "arm.com_m = [0.5, 0.1] must lie on the links (0 <= com_m <= link_lengths_m)");
  EXPECT_EQ(ErrorWith({"arm.torque_limit_nm=[100, 0]"}),
            f + "arm.torque_limit_nm = [100, 0] must hold two positive values");
  EXPECT_EQ(ErrorWith({"arm.nominal_inertia_scale=0"}), f + "arm.nominal_inertia_scale = 0 must lie in [0.1, 10]");
  EXPECT_EQ(ErrorWith({"arm.payload_kg=-1"}), f + "arm.payload_kg = -1 must be non-negative");
  EXPECT_EQ(ErrorWith({"arm.dob_cutoff_rad_per_sec=-300"}), f + "arm.dob_cutoff_rad_per_sec = -300 must be positive");
  EXPECT_EQ(ErrorWith({"arm.initial_joint_rad=[0.3, 3.14159]"}),
            f + "arm.initial_joint_rad = [0.3, 3.14159] is too close to a singular pose: |det J| / (l1 l2) = "
                "|sin q2| = 2.65358979335273e-06 < arm.min_manipulability = 0.05");
}

TEST(ArmParams, EveryConfigFilesArmPassesTheDesignCheck) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("config")) {
    if (e.path().extension() != ".yaml") continue;
    const scenario::Scenario s = scenario::LoadScenario(e.path().string());
    EXPECT_NO_THROW(CheckArmDesign(s.arm, s.timing.arm_period_sec)) << e.path();
    ++n;
  }
  EXPECT_GE(n, 1);
}

}  // namespace
}  // namespace mrvs::arm
