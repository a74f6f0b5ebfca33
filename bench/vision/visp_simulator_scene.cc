#include "visp_simulator_scene.h"

#include <cmath>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/robot/vpImageSimulator.h>

namespace mrvs::bench {

struct VispSimulatorScene::Impl {
  vpImageSimulator simulator;
  vpCameraParameters camera;
  vpImage<unsigned char> image;
};

VispSimulatorScene::VispSimulatorScene(const vision::CameraParams& c, const cv::Mat& texture)
    : impl_(std::make_unique<Impl>()) {
  impl_->camera.initPersProjWithoutDistortion(c.focal_px, c.focal_px, c.principal_point_px[0], c.principal_point_px[1]);
  impl_->image.resize(static_cast<unsigned int>(c.height_px), static_cast<unsigned int>(c.width_px));
  vpImage<unsigned char> tex(static_cast<unsigned int>(texture.rows), static_cast<unsigned int>(texture.cols));
  for (int r = 0; r < texture.rows; ++r)
    for (int k = 0; k < texture.cols; ++k) tex[r][k] = texture.at<unsigned char>(r, k);
  // The footprint's corners in the camera frame of the reference pose (pixel edges -1/2 and W - 1/2),
  // in vpImageSimulator's order: top-left, top-right, bottom-right, bottom-left.
  const double z = c.depth_m, f = c.focal_px, u0 = c.principal_point_px[0], v0 = c.principal_point_px[1];
  const double us[4] = {-0.5, c.width_px - 0.5, c.width_px - 0.5, -0.5};
  const double vs[4] = {-0.5, -0.5, c.height_px - 0.5, c.height_px - 0.5};
  vpColVector X[4];
  for (int i = 0; i < 4; ++i) {
    X[i].resize(3);
    X[i][0] = (us[i] - u0) * z / f;
    X[i][1] = (vs[i] - v0) * z / f;
    X[i][2] = z;
  }
  impl_->simulator.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  impl_->simulator.init(tex, X);
}

VispSimulatorScene::~VispSimulatorScene() = default;

cv::Mat VispSimulatorScene::Render(double theta_rad, double dx_m, double dy_m) {
  const vpHomogeneousMatrix cMt(dx_m, dy_m, 0.0, 0.0, 0.0, theta_rad);
  impl_->simulator.setCameraPosition(cMt);
  impl_->simulator.getImage(impl_->image, impl_->camera);
  return cv::Mat(static_cast<int>(impl_->image.getHeight()), static_cast<int>(impl_->image.getWidth()), CV_8UC1,
                 impl_->image.bitmap);
}

}  // namespace mrvs::bench
