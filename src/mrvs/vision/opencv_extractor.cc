#include "mrvs/vision/opencv_extractor.h"

#include <algorithm>
#include <chrono>

#include <opencv2/imgproc.hpp>

namespace mrvs::vision {

OpenCvExtractor::OpenCvExtractor(const FeatureParams& feature, const CameraParams& camera)
    : census_(feature, camera),
      kernel_(cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * kSupportPx + 1, 2 * kSupportPx + 1))) {}

Feature OpenCvExtractor::Extract(const cv::Mat& gray) {
  const auto start = std::chrono::steady_clock::now();
  Feature f;
  const CensusResult& c = census_.Run(gray);
  levels_ = c.levels;
  if (!c.failure.empty()) {
    f.reason = c.failure;
  } else {
    const BlobLevels& L = c.levels;
    cv::dilate(census_.mask()(c.window), support_, kernel_);
    double m00 = 0.0, m10 = 0.0, m01 = 0.0;
    for (int y = c.window.y; y < c.window.y + c.window.height; ++y) {
      const uint8_t* p = gray.ptr<uint8_t>(y);
      const uint8_t* in = support_.ptr<uint8_t>(y - c.window.y) - c.window.x;
      double row = 0.0, row_x = 0.0;
      for (int x = c.window.x; x < c.window.x + c.window.width; ++x) {
        if (!in[x]) continue;
        const double floor = L.Floor(x, y);
        const double w = std::clamp((floor - p[x]) / (floor - L.disc_level), 0.0, 1.0);
        row += w;
        row_x += w * x;
      }
      m00 += row;
      m10 += row_x;
      m01 += row * y;
    }
    f.valid = true;
    f.u_px = m10 / m00;
    f.v_px = m01 / m00;
    f.area_px = m00;
  }
  f.extract_time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return f;
}

}  // namespace mrvs::vision
