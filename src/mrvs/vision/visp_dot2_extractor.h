#pragma once
// Backend `visp_dot2`: ViSP's vpDot2 blob tracker.
//
//  - Every frame first runs the census (blob_census.h), which decides validity exactly as for the opencv
//    backend (no target, a cut target or a second blob is invalid and drops the track).
//  - Tracking: a vpDot2 on the frame (a vpImage sharing the frame's pixels), grey range [0, T] of the
//    census threshold. It is initialised on the first frame with a target, at a pixel of the census blob,
//    and re-initialised there whenever it is lost: track() fails, or its centre leaves the census blob.
//  - Sub-pixel centre: vpDot2 at full resolution is the centroid of whole pixels, whose quantisation reaches
//    0.15 px for a disc of 16 px radius. So the centre is measured by a second vpDot2 on a x4 bilinear
//    magnification of the measurement window, grey range [0, (D + B) / 2] (disc level D, background level
//    B): the centroid of the region inside the image's mid-level iso-contour, which for an anti-aliased
//    image is the target's edge to a small fraction of a pixel.
// The ViSP code lives in visp_dot2_extractor.cc, compiled as C++17: ViSP 3.5's headers are not valid C++20.
#include <memory>

#include "mrvs/vision/feature.h"

namespace mrvs::vision {

inline constexpr int kDot2Magnification = 4;

class VispDot2Extractor final : public FeatureExtractor {
 public:
  VispDot2Extractor(const FeatureParams& feature, const CameraParams& camera);
  ~VispDot2Extractor() override;
  Feature Extract(const cv::Mat& gray8u) override;
  const BlobLevels& last_levels() const override;

  /// How many times the tracker has been (re-)initialised.
  int initialisations() const;
  /// Whether a track is held (false before the first target and after a loss).
  bool tracking() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrvs::vision
