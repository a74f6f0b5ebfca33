#pragma once
// The census of dark blobs that both feature backends run first on every frame; it decides whether the
// frame holds exactly one measurable target and, if not, why (the reason the Feature carries).
//
//  1. Threshold T: feature.threshold when set, else Otsu's threshold of the histogram of the image averaged
//     over 4 x 4 blocks. The averaging divides the pixel noise by 4: on the full-resolution histogram a
//     noisy plane (noise_stddev 8) splits with more between-class variance than the few pixels of a small
//     dark target, and Otsu would cut the plane in two. When Otsu's classes are not feature.min_contrast
//     apart (it split the plane: a target of a few pixels' radius weighs too little in the histogram),
//     T is the mid-level between the median block and the darkest block, if those are 2 min_contrast apart.
//     Dark pixels: I <= T. No target when the dark class is empty or its mean is less than
//     feature.min_contrast below the bright class's mean.
//  2. Blobs: the outer contours of the dark pixels; a contour enclosing less than feature.min_area_px is a
//     speck and ignored. Zero blobs: no target; two or more: invalid (never a centre of the wrong one).
//  3. Border: the blob's bounding box must stay clear of the image edge by max(feature.border_margin_px,
//     kRingPx) pixels, so the target is whole and its measurement window (the box grown by kRingPx) lies
//     inside the image.
//  4. Levels: disc level D = median of the blob's dark pixels. The background: a linear ramp of grey levels
//     fitted by least squares to the ring (the outer kRingWidthPx pixels of the measurement window), twice,
//     the second time without the pixels more than 2.5 robust standard deviations off the first fit (the
//     floor's tile joints); B its value at the window's centre; the floor, the ramp lowered to the 5 %
//     quantile of the ring's residuals. A ramp, because a background brighter on one side of the disc
//     than on the other is what moves a centroid; it takes out the large-scale part of that. The target
//     is invalid when the floor anywhere in the window lies less than feature.min_contrast above D.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mrvs/vision/feature.h"
#include "mrvs/vision/params.h"

namespace mrvs::vision {

inline constexpr int kRingPx = 6;       // measurement window: the blob's box grown by this much
inline constexpr int kRingWidthPx = 3;  // its outer frame of this width samples the background

struct CensusResult {
  std::string failure;  // empty: exactly one measurable target; else the reason it is not
  BlobLevels levels;
  cv::Rect bbox;         // the target blob's bounding box (pixels)
  cv::Rect window;       // bbox grown by kRingPx, inside the image
  cv::Point seed;        // a pixel of the blob
  cv::Point2d centroid;  // centroid of the blob's outer contour (pixel-quantised: ~0.1 px)
  double contour_area_px = 0.0;
};

class BlobCensus {
 public:
  BlobCensus(const FeatureParams& feature, const CameraParams& camera);
  /// Runs the census on a width x height CV_8UC1 image; the result stays valid until the next call.
  const CensusResult& Run(const cv::Mat& gray8u);
  /// The dark pixels of the last run (CV_8UC1, 255 where I <= T), set from step 2 on.
  const cv::Mat& mask() const { return mask_; }

 private:
  /// 1. The threshold from the histogram of 4 x 4 block averages, and the separation of the two classes
  /// it makes (below the minimum contrast: no target).
  int Threshold(const cv::Mat& gray, double* separation);
  /// 2. The one blob of dark pixels large enough; null (and result_.failure) when there is none or more.
  const std::vector<cv::Point>* FindBlob(const cv::Mat& gray, int threshold);
  /// 3. Its box, window and seed; false (and result_.failure) when it is too near the border.
  bool PlaceWindow(const std::vector<cv::Point>& target);
  /// 4. The disc's level and the background ramp through the ring around the window.
  void FitLevels(const cv::Mat& gray, int threshold);

  FeatureParams params_;
  int width_, height_;
  cv::Mat half_, quarter_;  // block averages for the threshold
  cv::Mat mask_;            // CV_8UC1, dark pixels 255
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<cv::Point3d> ring_;  // (u, v, grey level) of the ring's pixels
  std::vector<double> residuals_;
  CensusResult result_;
};

/// Throws RunError unless `gray8u` is a width x height CV_8UC1 image.
void CheckImage(const cv::Mat& gray8u, int width, int height);

/// Otsu's threshold of a 256-bin histogram: the level T maximising the between-class variance of
/// {I <= T} and {I > T}; -1 when the histogram holds fewer than two distinct levels.
int OtsuThreshold(const std::array<double, 256>& histogram);

}  // namespace mrvs::vision
