// Area downscaling: the 3 : 2 fast path gives OpenCV's INTER_AREA pixels, computed here by OpenCV.
#include "mrvs/io/image_scale.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace mrvs::io {
namespace {

// At most one grey level apart (OpenCV sums float weights: a mean within rounding error of a half can
// round either way), and on at most 1 % of the pixels.
void ExpectOpenCvAreaPixels(const cv::Mat& src, cv::Size size) {
  cv::Mat ours, theirs;
  AreaDownscale(src, size, ours);
  cv::resize(src, theirs, size, 0, 0, cv::INTER_AREA);
  ASSERT_EQ(ours.size(), size);
  cv::Mat diff;
  cv::absdiff(ours, theirs, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);
  EXPECT_LE(cv::countNonZero(diff), static_cast<int>(0.01 * size.area()));
}

TEST(AreaDownscale, ThreeToTwoIsOpenCvsAreaAverage) {
  cv::Mat noise(720, 960, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  ExpectOpenCvAreaPixels(noise, {640, 480});
  cv::Mat edges(720, 960, CV_8UC1, cv::Scalar(30));
  cv::circle(edges, {480, 360}, 101, cv::Scalar(220), -1, cv::LINE_AA);
  cv::line(edges, {0, 1}, {959, 718}, cv::Scalar(255), 1);
  ExpectOpenCvAreaPixels(edges, {640, 480});
  // A block of one value stays that value, and the weights sum to one.
  cv::Mat flat(9, 12, CV_8UC1, cv::Scalar(200)), out;
  AreaDownscale(flat, {8, 6}, out);
  EXPECT_EQ(cv::countNonZero(out != 200), 0);
}

TEST(AreaDownscale, OtherRatiosAreOpenCvs) {
  cv::Mat noise(480, 640, CV_8UC1);
  cv::RNG rng(6);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(500, 376)}) {
    cv::Mat ours, theirs;
    AreaDownscale(noise, size, ours);
    cv::resize(noise, theirs, size, 0, 0, cv::INTER_AREA);
    EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << size;
  }
}

}  // namespace
}  // namespace mrvs::io
