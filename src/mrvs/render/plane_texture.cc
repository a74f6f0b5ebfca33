#include "mrvs/render/plane_texture.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace mrvs::render {

namespace {

constexpr int kTexels = 500;  // one tile: 500 x 2 mm = 1 m
constexpr double kTexelM = 0.002;
constexpr int kJointEvery = 25;  // tile joints every 5 cm
constexpr double kMeanLevel = 181.0;
constexpr double kGrainStddev = 3.0;
constexpr double kJointDepth = 8.0;  // joints are this much darker
constexpr double kShadingAmplitude = 4.0;
constexpr double kPi = 3.14159265358979323846;

}  // namespace

PlaneTexture MakePlaneTexture(uint64_t seed) {
  // Grain: white noise smoothed over about a texel, with wrapped borders so the tile repeats seamlessly.
  cv::Mat white(kTexels, kTexels, CV_32F);
  cv::RNG rng(seed * 0x9E3779B97F4A7C15ULL + 0x5851F42D4C957F2DULL);
  rng.fill(white, cv::RNG::NORMAL, 0.0, 1.0);
  const int pad = 8;
  cv::Mat padded, smooth;
  cv::copyMakeBorder(white, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
  cv::GaussianBlur(padded, smooth, cv::Size(0, 0), 0.8);
  cv::Mat grain = smooth(cv::Rect(pad, pad, kTexels, kTexels)).clone();
  cv::Scalar mean, stddev;
  cv::meanStdDev(grain, mean, stddev);
  grain = (grain - mean[0]) * (kGrainStddev / stddev[0]);

  PlaneTexture t;
  t.texel_m = kTexelM;
  t.texels.create(kTexels, kTexels, CV_8UC1);
  const double w = 2.0 * kPi / kTexels;                    // whole periods per tile keep the shading seamless
  std::vector<double> along_c(kTexels), along_r(kTexels);  // the shading is a sum of one term per axis
  for (int i = 0; i < kTexels; ++i) {
    along_c[i] = std::sin(w * i + 0.7);
    along_r[i] = std::cos(2.0 * w * i - 0.4);
  }
  for (int r = 0; r < kTexels; ++r) {
    for (int c = 0; c < kTexels; ++c) {
      double level = kMeanLevel + grain.at<float>(r, c);
      level += kShadingAmplitude * 0.5 * (along_c[c] + along_r[r]);
      if (r % kJointEvery == 0 || c % kJointEvery == 0) level -= kJointDepth;
      t.texels.at<uint8_t>(r, c) =
          static_cast<uint8_t>(std::clamp(std::lround(level), long{kPlaneMinLevel}, long{kPlaneMaxLevel}));
    }
  }
  return t;
}

}  // namespace mrvs::render
