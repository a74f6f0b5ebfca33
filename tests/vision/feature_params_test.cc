// The scenario keys of the feature section this module added, and the census's Otsu threshold.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/test/scenario_util.h"
#include "mrvs/vision/blob_census.h"

namespace mrvs::vision {
namespace {

std::string ErrorWith(const std::vector<std::string>& sets) { return test::ScenarioError(sets); }

TEST(FeatureParams, MinContrastIsReadAndChecked) {
  EXPECT_EQ(scenario::LoadScenario("config/default.yaml").feature.min_contrast, 30.0);
  EXPECT_EQ(scenario::LoadScenario("config/default.yaml", {"feature.min_contrast=55"}).feature.min_contrast, 55.0);
  EXPECT_EQ(ErrorWith({"feature.min_contrast=0"}),
            "config/default.yaml: feature.min_contrast = 0 must lie in [1, 254]");
  EXPECT_EQ(ErrorWith({"feature.backend=visp_dot2", "feature.min_contrast=300"}),
            "config/default.yaml: feature.min_contrast = 300 must lie in [1, 254]");
}

TEST(Otsu, SplitsTwoClassesBetweenThem) {
  std::array<double, 256> h{};
  h[40] = 800;
  h[180] = 300000;
  const int t = OtsuThreshold(h);
  EXPECT_GE(t, 40);
  EXPECT_LT(t, 180);
  // Otsu's threshold maximises w0 w1 (m0 - m1)^2; for two spread classes compare with brute force.
  std::array<double, 256> g{};
  for (int i = 30; i <= 60; ++i) g[i] = 50.0 + (i % 7);
  for (int i = 150; i <= 210; ++i) g[i] = 4000.0 + 37.0 * (i % 5);
  double best = -1.0;
  int best_t = -1;
  for (int t2 = 0; t2 < 255; ++t2) {
    double w0 = 0, s0 = 0, w1 = 0, s1 = 0;
    for (int i = 0; i <= t2; ++i) {
      w0 += g[i];
      s0 += i * g[i];
    }
    for (int i = t2 + 1; i < 256; ++i) {
      w1 += g[i];
      s1 += i * g[i];
    }
    if (w0 == 0 || w1 == 0) continue;
    const double b = w0 * w1 * (s0 / w0 - s1 / w1) * (s0 / w0 - s1 / w1);
    if (b > best) {
      best = b;
      best_t = t2;
    }
  }
  EXPECT_EQ(OtsuThreshold(g), best_t);
  std::array<double, 256> flat{};
  flat[100] = 10;
  EXPECT_EQ(OtsuThreshold(flat), -1);  // one level: nothing to split
}

}  // namespace
}  // namespace mrvs::vision
