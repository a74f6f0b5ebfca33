#include "mrvs/scenario/camera_identity.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "mrvs/scenario/loader.h"

namespace mrvs::scenario {
namespace {

using ::testing::Contains;
using ::testing::Not;

CameraIdentity Of(const std::vector<std::string>& sets, const std::string& file = "config/default.yaml") {
  return CameraIdentityOf(LoadScenario(file, sets));
}

TEST(CameraIdentity, ListsResolvedValuesSortedWithDefaultsAndHashesThem) {
  const CameraIdentity id = Of({});
  EXPECT_TRUE(std::is_sorted(id.keys.begin(), id.keys.end()));
  EXPECT_THAT(id.keys, Contains("camera.focal_px=800"));
  EXPECT_THAT(id.keys, Contains("camera.supersampling=4"));  // a default, not written in the file
  EXPECT_THAT(id.keys, Contains("timing.output_period_sec=0.04"));
  EXPECT_THAT(id.keys, Contains("target.type=circle"));
  std::string text;
  for (const auto& k : id.keys) text += k + "\n";
  EXPECT_EQ(id.hash, HashText(text));  // the hash is of exactly these lines
  EXPECT_EQ(Of({}).hash, id.hash);     // and the same scenario gives the same hash
}

TEST(CameraIdentity, ChangesWithWhatTheCameraDoesAndNothingElse) {
  const std::string base = Of({}).hash;
  for (const char* camera_relevant :
       {"camera.focal_px=900", "camera.noise_stddev=2", "seed=7", "feature.backend=visp_dot2", "target.radius_m=0.09",
        "faults.drop_every=5", "output.video=false"})
    EXPECT_NE(Of({camera_relevant}).hash, base) << camera_relevant;
  // The controller, the plant, the run's length, the timeouts and the plots are the controller's business.
  for (const std::vector<std::string>& other :
       std::vector<std::vector<std::string>>{{"controller.type=multirate_feedback_repetitive"},
                                             {"plant.kp=800", "arm.workspace_kp=[800, 800]"},
                                             {"duration_sec=2.0"},
                                             {"pipeline.peer_timeout_sec=9"},
                                             {"output.plots=false"}})
    EXPECT_EQ(Of(other).hash, base) << other.front();
  // An explicit default is the same scenario as an omitted one.
  EXPECT_EQ(Of({"camera.supersampling=4"}).hash, base);
}

// The keys come from the resolved scenario (keys.h's Visit): a list of maps by index, a long list whole.
TEST(CameraIdentity, TakesEveryCameraKeyOfTheResolvedScenario) {
  std::string drops = "faults.drop_frames=[";
  for (int i = 0; i < 120; ++i) drops += (i ? ", " : "") + std::to_string(2 * i + 1);  // frames < 250
  const CameraIdentity id =
      Of({"target={type: harmonics, center_m: [0.18, 0.4], period_sec: 1, terms: [{k: 1, amplitude_m: [0.05, 0.02]}, "
          "{k: 3, amplitude_m: [0.01, 0.0], phase_rad: [0.5, 0.0]}]}",
          drops + "]"});
  EXPECT_THAT(id.keys, Contains("target.terms[1].k=3"));
  EXPECT_THAT(id.keys, Contains("target.terms[1].phase_rad=[0.5, 0]"));
  EXPECT_THAT(id.keys, Contains("target.type=harmonics"));
  EXPECT_THAT(id.keys, Contains(drops + "]")) << "never shortened";
  EXPECT_THAT(id.keys, Not(Contains(::testing::StartsWith("target.radius_m")))) << "the circle's keys are unused";
  for (const std::string& k : id.keys)
    EXPECT_TRUE(k.rfind("camera.", 0) == 0 || k.rfind("feature.", 0) == 0 || k.rfind("target.", 0) == 0 ||
                k.rfind("seed=", 0) == 0 || k.rfind("timing.output_period_sec=", 0) == 0 ||
                k.rfind("arm.link_lengths_m=", 0) == 0 || k.rfind("faults.", 0) == 0 || k.rfind("output.", 0) == 0)
        << k;
  // Every key of the camera's sections is there, as the resolved scenario has it.
  const Scenario s = LoadScenario("config/default.yaml");
  for (const auto& [key, value] : ResolvedKeys(s)) {
    if (key.rfind("camera.", 0) == 0 || key.rfind("feature.", 0) == 0) {
      EXPECT_THAT(Of({}).keys, Contains(key + "=" + value));
    }
  }
}

TEST(CameraIdentity, NamesEachDifferingKey) {
  const CameraIdentity a = Of({}), b = Of({"camera.focal_px=900", "seed=7"});
  EXPECT_EQ(DescribeKeyDifferences(a.keys, b.keys),
            "camera.focal_px = 800 (camera) vs 900 (here), seed = 1 (camera) vs 7 (here)");
  EXPECT_EQ(DescribeKeyDifferences(a.keys, a.keys), "");
  EXPECT_EQ(DescribeKeyDifferences({"a=1", "b=2"}, {"b=2", "c=3"}),
            "a = 1 (camera) vs - (here), c = - (camera) vs 3 (here)");
}

}  // namespace
}  // namespace mrvs::scenario
