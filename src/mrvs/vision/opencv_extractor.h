#pragma once
// Backend `opencv`: the census (blob_census.h: threshold, outer contours, validity), then the sub-pixel
// centre as the centroid of grey-level weights over the support S (the blob's dark pixels grown by
// kSupportPx, a disc of that radius, inside the measurement window):
//
//   w = clamp((B_f - I) / (B_f - D), 0, 1),   (u, v) = sum_S w (x, y) / sum_S w,   area = sum_S w,
//
// with D the disc level and B_f(x, y) the background floor (BlobLevels::Floor: the ramp fitted to the plane
// around the blob, lowered to its 5 % quantile). For an anti-aliased image a pixel's grey level is
// I = c D + (1 - c) B for its coverage c by the target, so w is that coverage, up to (1 - c) (B_f - B) /
// (B_f - D): the centroid is the disc's area's, not that of a pixel-quantised blob, and the area is the
// disc's in square pixels. The floor (rather than the ramp itself) and the support keep the plane's
// texture out of the sums: a plane pixel brighter than the floor weighs nothing.
#include "mrvs/vision/blob_census.h"
#include "mrvs/vision/feature.h"

namespace mrvs::vision {

inline constexpr int kSupportPx = 3;

class OpenCvExtractor final : public FeatureExtractor {
 public:
  OpenCvExtractor(const FeatureParams& feature, const CameraParams& camera);
  Feature Extract(const cv::Mat& gray8u) override;
  const BlobLevels& last_levels() const override { return levels_; }

 private:
  BlobCensus census_;
  BlobLevels levels_;
  cv::Mat kernel_;   // disc of radius kSupportPx
  cv::Mat support_;  // the support S within the window
};

}  // namespace mrvs::vision
