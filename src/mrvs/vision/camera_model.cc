#include "mrvs/vision/camera_model.h"

#include <cmath>

#include "mrvs/common/error.h"

namespace mrvs::vision {

Eigen::Matrix2d CameraRotation(double theta_rad) {
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  Eigen::Matrix2d r;
  r << c, s, -s, c;
  return r;
}

CameraModel::CameraModel(const CameraParams& params) : params_(params) {
  MRVS_CHECK(params.focal_px > 0.0 && params.depth_m > 0.0, "camera focal_px and depth_m must be positive");
}

Eigen::Vector2d CameraModel::Project(const Eigen::Vector2d& p_WC, double theta_rad, const Eigen::Vector2d& p_WO) const {
  const Eigen::Vector2d xi = (params_.focal_px / params_.depth_m) * (CameraRotation(theta_rad) * (p_WO - p_WC));
  return principal_point_px() + xi;
}

Eigen::Vector2d CameraModel::WorkspaceError(const Eigen::Vector2d& uv_px, double theta_rad) const {
  // R(theta) is a rotation, so its inverse is its transpose.
  return metres_per_px() * (CameraRotation(theta_rad).transpose() * (uv_px - principal_point_px()));
}

Eigen::Vector2d CameraModel::BackProject(const Eigen::Vector2d& p_WC, double theta_rad,
                                         const Eigen::Vector2d& uv_px) const {
  return p_WC + WorkspaceError(uv_px, theta_rad);
}

}  // namespace mrvs::vision
