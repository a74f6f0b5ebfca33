#include "mrvs/pipeline/lcm_link.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mrvs/scenario/loader.h"

namespace mrvs::pipeline {
namespace {

const scenario::Scenario& Default() {
  static const scenario::Scenario s = scenario::LoadScenario("config/default.yaml");
  return s;
}

mrvs::lcmt_mrvs_capture_request Request(int64_t seq) {
  mrvs::lcmt_mrvs_capture_request r{};
  r.seq = seq;
  r.t_sec = static_cast<double>(seq) * Default().timing.output_period_sec;
  r.p_WC_m[0] = 0.3;
  r.p_WC_m[1] = 0.4;
  r.theta_rad = 1.9;
  r.depth_m = Default().camera.depth_m;
  return r;
}

mrvs::lcmt_mrvs_feature Answer(const mrvs::lcmt_mrvs_capture_request& r) {
  mrvs::lcmt_mrvs_feature f{};
  f.seq = r.seq;
  f.t_capture_sec = r.t_sec;
  f.status = mrvs::lcmt_mrvs_feature::STATUS_VALID;
  f.u_px = 320.5;
  f.v_px = 200.0;
  f.area_px = 1200;
  f.u_true_px = 320.4;
  f.v_true_px = 200.1;
  return f;
}

TEST(CheckCaptureRequest, AcceptsTheNextFrameOrARepeat) {
  EXPECT_EQ(CheckCaptureRequest(Request(0), -1, Default()), "");
  EXPECT_EQ(CheckCaptureRequest(Request(8), 7, Default()), "");
  EXPECT_EQ(CheckCaptureRequest(Request(7), 7, Default()), "");  // a re-request
}

TEST(CheckCaptureRequest, RefusesUnsoundValues) {
  const auto& s = Default();
  EXPECT_EQ(CheckCaptureRequest(Request(9), 7, s), "seq 9 after 7");
  auto r = Request(1);
  r.seq = std::numeric_limits<int64_t>::max();
  EXPECT_EQ(CheckCaptureRequest(r, 0, s), "seq 9223372036854775807 after 0");
  r = Request(1);
  r.t_sec = 0.05;
  EXPECT_EQ(CheckCaptureRequest(r, 0, s), "t_sec = 0.05 for frame 1");
  r = Request(1);
  r.p_WC_m[0] = std::nan("");
  EXPECT_EQ(CheckCaptureRequest(r, 0, s), "a camera pose that is not finite");
  r = Request(1);
  r.theta_rad = std::numeric_limits<double>::infinity();
  EXPECT_EQ(CheckCaptureRequest(r, 0, s), "a camera pose that is not finite");
  r = Request(1);
  r.p_WC_m[0] = 0.8;  // |p| = 0.894 m > l1 + l2 = 0.7 m
  EXPECT_EQ(CheckCaptureRequest(r, 0, s), "camera position beyond the arm's reach of 0.7 m");
  r = Request(1);
  r.depth_m = 2.0;
  EXPECT_EQ(CheckCaptureRequest(r, 0, s), "depth_m = 2");
  r = Request(1);
  r.attempt = -1;
  EXPECT_EQ(CheckCaptureRequest(r, 0, s), "attempt -1");
}

TEST(CheckFeatureAnswer, AcceptsASoundAnswerAndAFrameWithoutCentre) {
  const auto r = Request(3);
  EXPECT_EQ(CheckFeatureAnswer(Answer(r), r, Default().camera), "");
  for (int8_t status : {mrvs::lcmt_mrvs_feature::STATUS_NOT_FOUND, mrvs::lcmt_mrvs_feature::STATUS_DROPPED}) {
    auto f = Answer(r);
    f.status = status;
    f.u_px = f.v_px = std::nan("");
    f.reason = "no target";
    EXPECT_EQ(CheckFeatureAnswer(f, r, Default().camera), "") << "status " << int{status};
  }
}

TEST(CheckFeatureAnswer, RefusesUnsoundValues) {
  const auto r = Request(3);
  const auto& cam = Default().camera;  // 640 x 480
  auto f = Answer(r);
  f.u_px = std::nan("");
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "u_px = nan, v_px = 200, area_px = 1200");
  f = Answer(r);
  f.v_px = 1e308;
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "centre (320.5, 1e+308) px outside the 640 x 480 image");
  f = Answer(r);
  f.u_px = -3;
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "centre (-3, 200) px outside the 640 x 480 image");
  f = Answer(r);
  f.area_px = 0;
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "area_px = 0");
  f = Answer(r);
  f.t_capture_sec = 1.0;
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "t_capture_sec = 1 for a request at 0.12");
  f = Answer(r);
  f.status = 5;
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "status = 5");
  f.status = -1;
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "status = -1");
  f = Answer(r);
  f.p_WO_true_m[1] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "a true centre or position that is not finite");
  f = Answer(r);
  f.render_time_us = -1;
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "a stage time of -1 us");
  f.render_time_us = 1e9;  // as FormatDouble writes it, the CSV files' form (fmt's "{}" writes 1000000000)
  EXPECT_EQ(CheckFeatureAnswer(f, r, cam), "a stage time of 1e+09 us");
}

}  // namespace
}  // namespace mrvs::pipeline
