// The camera and feature parameters validate themselves (params.h): a default passes, and each broken
// rule is reported with the struct's own field, its value and the rule.
#include "mrvs/vision/params.h"

#include <gtest/gtest.h>

#include <string>

#include "mrvs/test/test_util.h"

namespace mrvs::vision {
namespace {

template <class Params, class Change>
std::string With(Change change) {
  Params p;
  change(p);
  return test::BrokenRule(p);
}

TEST(CameraParams, EachRuleNamesItsField) {
  EXPECT_EQ(test::BrokenRule(CameraParams{}), "");
  using C = CameraParams;
  EXPECT_EQ(With<C>([](C& c) { c.width_px = 15; }), "width_px = 15 must lie in [16, 4096]");
  EXPECT_EQ(With<C>([](C& c) { c.width_px = 4097; }), "width_px = 4097 must lie in [16, 4096]");
  EXPECT_EQ(With<C>([](C& c) { c.height_px = 0; }), "height_px = 0 must lie in [16, 4096]");
  EXPECT_EQ(With<C>([](C& c) { c.focal_px = 0.0; }), "focal_px = 0 must be positive");
  EXPECT_EQ(With<C>([](C& c) {
              c.principal_point_px = {700.0, 240.0};
            }),
            "principal_point_px = [700, 240] must lie inside the image [0, 640] x [0, 480]");
  EXPECT_EQ(With<C>([](C& c) {
              c.principal_point_px = {320.0, -1.0};
            }),
            "principal_point_px = [320, -1] must lie inside the image [0, 640] x [0, 480]");
  EXPECT_EQ(With<C>([](C& c) { c.principal_point_px = {640.0, 480.0}; }), "");  // on the image's edge
  EXPECT_EQ(With<C>([](C& c) { c.depth_m = -1.0; }), "depth_m = -1 must be positive");
  EXPECT_EQ(With<C>([](C& c) { c.noise_stddev = 65.0; }), "noise_stddev = 65 must lie in [0, 64]");
  EXPECT_EQ(With<C>([](C& c) { c.blur_sigma_px = -0.5; }), "blur_sigma_px = -0.5 must lie in [0, 20]");
  EXPECT_EQ(With<C>([](C& c) { c.light_gain = 0.01; }), "light_gain = 0.01 must lie in [0.05, 4]");
  EXPECT_EQ(With<C>([](C& c) { c.supersampling = 9; }), "supersampling = 9 must lie in [1, 8]");
}

TEST(FeatureParams, EachRuleNamesItsField) {
  EXPECT_EQ(test::BrokenRule(FeatureParams{}), "");
  using F = FeatureParams;
  EXPECT_EQ(With<F>([](F& f) { f.threshold = 128; }), "");
  EXPECT_EQ(With<F>([](F& f) { f.threshold = 0; }), "threshold = 0 must be -1 (Otsu) or a grey level in [1, 254]");
  EXPECT_EQ(With<F>([](F& f) { f.threshold = 300; }), "threshold = 300 must be -1 (Otsu) or a grey level in [1, 254]");
  EXPECT_EQ(With<F>([](F& f) { f.min_area_px = -1.0; }), "min_area_px = -1 must be non-negative");
  EXPECT_EQ(With<F>([](F& f) { f.border_margin_px = 101.0; }), "border_margin_px = 101 must lie in [0, 100]");
  EXPECT_EQ(With<F>([](F& f) { f.min_contrast = 0.0; }), "min_contrast = 0 must lie in [1, 254]");
}

}  // namespace
}  // namespace mrvs::vision
