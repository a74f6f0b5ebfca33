#pragma once
// Camera intrinsics and image effects (the scenario's `camera` section), and feature extraction settings
// (`feature`). The camera looks straight down at the target plane from depth_m.
#include <array>
#include <string>

#include "mrvs/common/param_error.h"

namespace mrvs::vision {

struct CameraParams {
  int width_px = 640;
  int height_px = 480;
  double focal_px = 800.0;                                    // f of eq (27), in pixels
  std::array<double, 2> principal_point_px = {320.0, 240.0};  // u0, v0
  double depth_m = 1.0;                                       // z of eq (27)
  double noise_stddev = 0.0;                                  // Gaussian pixel noise, grey levels (0..255)
  double blur_sigma_px = 0.0;                                 // Gaussian blur of the image, pixels (0: none)
  double light_gain = 1.0;                                    // multiplies the scene brightness (lighting change)
  int supersampling = 4;                                      // anti-aliasing: samples per pixel along each axis

  /// Image sizes in [16, 4096], focal length and depth positive, the principal point inside the image,
  /// noise in [0, 64], blur in [0, 20], light_gain in [0.05, 4], supersampling in [1, 8].
  bool IsValid(ParamError* error) const;
};

enum class FeatureBackend { kOpenCv, kVispDot2 };

struct FeatureParams {
  FeatureBackend backend = FeatureBackend::kOpenCv;
  int threshold = -1;             // grey level separating the dark target from the plane; -1: Otsu
  double min_area_px = 20.0;      // smaller blobs are ignored as noise
  double border_margin_px = 1.0;  // a blob touching the image border within this margin is cut: invalid
  double min_contrast = 30.0;     // grey levels the target must lie below the plane around it

  /// threshold -1 or in [1, 254], min_area_px non-negative, border_margin_px in [0, 100], min_contrast in
  /// [1, 254].
  bool IsValid(ParamError* error) const;
};

}  // namespace mrvs::vision
