#pragma once
// Pinhole camera looking straight down at the target plane from the known depth z (paper Sec. 4.1).
//
//   eq (27):  xi = (f / z) R(theta) (p_WO - p_WC),   R(theta) = [[cos theta, sin theta], [-sin theta, cos theta]]
//             u = u0 + xi_1,  v = v0 + xi_2          (pixels; f = focal_px, (u0, v0) = principal_point_px)
//
// Pixel convention (shared by the renderer and both feature extractors): (u, v) = (column, row) with the
// centre of pixel (i, j) at u = i, v = j; u grows to the right, v downwards. Pixel (i, j) covers
// [i - 1/2, i + 1/2] x [j - 1/2, j + 1/2].
//
// Camera frame C: x_C along the image's u axis, y_C along v, z_C the optical axis towards the plane. In the
// world plane, x_C = (cos theta, sin theta) and y_C = (-sin theta, cos theta), so a point's camera
// coordinates are R(theta) (p_W - p_WC) and its depth is z.
#include <Eigen/Core>

#include "mrvs/vision/params.h"

namespace mrvs::vision {

/// R(theta) of eq (27): world plane -> camera frame.
Eigen::Matrix2d CameraRotation(double theta_rad);

class CameraModel {
 public:
  explicit CameraModel(const CameraParams& params);

  /// eq (27): pixel position (u, v) of the world-plane point p_WO seen from the camera at p_WC, theta.
  Eigen::Vector2d Project(const Eigen::Vector2d& p_WC, double theta_rad, const Eigen::Vector2d& p_WO) const;
  /// iota^-1(theta) of Fig. 7: from a pixel position back to the workspace error p_WO - p_WC [m],
  /// (z / f) R(theta)^T ((u, v) - (u0, v0)). Exact inverse of Project for a fixed theta.
  Eigen::Vector2d WorkspaceError(const Eigen::Vector2d& uv_px, double theta_rad) const;
  /// The world-plane point seen at pixel (u, v): p_WC + WorkspaceError(uv, theta).
  Eigen::Vector2d BackProject(const Eigen::Vector2d& p_WC, double theta_rad, const Eigen::Vector2d& uv_px) const;

  /// Metres on the target plane per pixel, z / f.
  double metres_per_px() const { return params_.depth_m / params_.focal_px; }
  Eigen::Vector2d principal_point_px() const { return {params_.principal_point_px[0], params_.principal_point_px[1]}; }
  const CameraParams& params() const { return params_; }

 private:
  CameraParams params_;
};

}  // namespace mrvs::vision
