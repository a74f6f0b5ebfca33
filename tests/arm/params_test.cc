// The arm section of the scenario: defaults, the keys this module added, and bad parameters rejected
// with one clear line naming file, key, value and rule. Every config file's arm passes the design check.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/test/scenario_util.h"

namespace mrvs::arm {
namespace {

std::string ErrorWith(const std::vector<std::string>& sets) { return test::ScenarioError(sets); }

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
