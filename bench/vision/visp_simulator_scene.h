#pragma once
// The reference for the renderer's speed: ViSP's own vpImageSimulator drawing the same scene (the plane,
// its texture and the target disc) for the same camera. vpImageSimulator draws a textured planar
// rectangle, so the scene is handed to it as a texture: the camera's footprint on the plane as the
// renderer draws it at twice the resolution, mapped onto the footprint's rectangle at depth z. Its ViSP
// code is compiled as C++17 (ViSP 3.5's headers are not valid C++20); this header includes no ViSP.
#include <memory>

#include <opencv2/core.hpp>

#include "mrvs/vision/params.h"

namespace mrvs::bench {

class VispSimulatorScene {
 public:
  /// `texture`: the footprint of the camera at its reference pose, any resolution, CV_8UC1.
  VispSimulatorScene(const vision::CameraParams& camera, const cv::Mat& texture);
  ~VispSimulatorScene();
  /// Renders the rectangle seen from the reference pose turned by theta_rad about the optical axis and
  /// shifted by (dx_m, dy_m) in the plane, bilinear interpolation; returns the image (CV_8UC1 view).
  cv::Mat Render(double theta_rad, double dx_m, double dy_m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrvs::bench
