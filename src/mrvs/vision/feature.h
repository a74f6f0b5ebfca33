#pragma once
// The feature point measured in an image: the pixel centre of the dark target, its area, whether it is
// valid and, when not, why. Two backends (feature.backend):
//   opencv     threshold, outer contours, then the sub-pixel centroid of grey-level weights (opencv_extractor.h)
//   visp_dot2  ViSP's vpDot2 blob tracker on a vpImage, initialised on the first frame and re-initialised
//              when lost; sub-pixel centre by vpDot2 on a magnified view of the dot (visp_dot2_extractor.h)
// Both first run the same census of dark blobs (blob_census.h), which makes the guarantee that a wrong centre
// is never reported: no target, a target cut by the image border, or more than one dark blob is invalid,
// with a reason. Pixel convention: camera_model.h (centre of pixel (i, j) at u = i, v = j).
#include <limits>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "mrvs/vision/params.h"

namespace mrvs::vision {

struct Feature {
  bool valid = false;
  std::string reason;                                      // why the feature is invalid; empty when valid
  double u_px = std::numeric_limits<double>::quiet_NaN();  // target centre, pixels (NaN when invalid)
  double v_px = std::numeric_limits<double>::quiet_NaN();
  double area_px = 0.0;          // target area, square pixels (0 when invalid)
  double extract_time_us = 0.0;  // wall time of Extract()
};

/// Grey levels behind the last measurement (diagnostics; they also let a caller predict the noise of
/// the centre). NaN / -1 before a measurement or when the census found no single target. The plane around
/// the target is modelled as a linear ramp of grey levels fitted to the ring around the blob,
///   background(u, v) = background_level + slope_u (u - centre_u) + slope_v (v - centre_v),
/// and its floor as the same ramp shifted down to the ring's 5 % quantile (floor_offset <= 0).
struct BlobLevels {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int threshold = -1;                       // census threshold (Otsu or feature.threshold)
  double disc_level = kNaN;                 // median grey level of the blob
  double background_level = kNaN;           // the ramp at the window's centre
  double slope_u = kNaN, slope_v = kNaN;    // grey levels per pixel
  double centre_u = kNaN, centre_v = kNaN;  // the window's centre, pixels
  double floor_offset = kNaN;               // 5 % quantile of the ring's residuals from the ramp
  /// The ramp, and the floor, at pixel (u, v).
  double Background(double u, double v) const {
    return background_level + slope_u * (u - centre_u) + slope_v * (v - centre_v);
  }
  double Floor(double u, double v) const { return Background(u, v) + floor_offset; }
};

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  /// Measures the target in a width x height CV_8UC1 image (RunError on another size or type).
  virtual Feature Extract(const cv::Mat& gray8u) = 0;
  /// The levels of the last Extract().
  virtual const BlobLevels& last_levels() const = 0;
};

/// The backend named by feature.backend, for images of camera.width_px x camera.height_px.
std::unique_ptr<FeatureExtractor> MakeFeatureExtractor(const FeatureParams& feature, const CameraParams& camera);

}  // namespace mrvs::vision
