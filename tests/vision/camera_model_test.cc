// eq (27) and its inverse iota^-1(theta), against hand-computed values and each other.
#include "mrvs/vision/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mrvs::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

CameraParams Camera() {
  CameraParams c;
  c.focal_px = 800.0;
  c.depth_m = 0.8;
  c.principal_point_px = {300.0, 250.0};
  return c;
}

TEST(CameraModel, ProjectsLikeEq27) {
  const CameraModel m(Camera());
  const Eigen::Vector2d p_WC(0.3, 0.4);
  // f / z = 1000 px/m. theta = 0: xi = 1000 (p_WO - p_WC).
  Eigen::Vector2d uv = m.Project(p_WC, 0.0, p_WC + Eigen::Vector2d(0.01, -0.02));
  EXPECT_NEAR(uv.x(), 300.0 + 10.0, 1e-9);
  EXPECT_NEAR(uv.y(), 250.0 - 20.0, 1e-9);
  // theta = pi/2: R = [[0, 1], [-1, 0]], xi = 1000 (dY, -dX).
  uv = m.Project(p_WC, kPi / 2, p_WC + Eigen::Vector2d(0.01, -0.02));
  EXPECT_NEAR(uv.x(), 300.0 - 20.0, 1e-9);
  EXPECT_NEAR(uv.y(), 250.0 - 10.0, 1e-9);
  // theta = pi/6 on dX = 0.02 only: xi = 1000 * 0.02 (cos, -sin) = (17.3205..., -10).
  uv = m.Project(p_WC, kPi / 6, p_WC + Eigen::Vector2d(0.02, 0.0));
  EXPECT_NEAR(uv.x(), 300.0 + 20.0 * std::sqrt(3.0) / 2.0, 1e-9);
  EXPECT_NEAR(uv.y(), 250.0 - 10.0, 1e-9);
  // Only the relative position matters.
  EXPECT_LT((m.Project(Eigen::Vector2d(1, 2), 0.7, Eigen::Vector2d(1.05, 2.01)) -
             m.Project(Eigen::Vector2d::Zero(), 0.7, Eigen::Vector2d(0.05, 0.01)))
                .norm(),
            1e-9);
}

TEST(CameraModel, WorkspaceErrorInvertsTheProjection) {
  const CameraModel m(Camera());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-0.2, 0.2), angle(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p_WC(pos(rng), pos(rng)), p_WO(pos(rng), pos(rng));
    const double theta = angle(rng);
    const Eigen::Vector2d uv = m.Project(p_WC, theta, p_WO);
    EXPECT_LT((m.WorkspaceError(uv, theta) - (p_WO - p_WC)).norm(), 1e-12);  // round-off of ~1e3 px values
    EXPECT_LT((m.BackProject(p_WC, theta, uv) - p_WO).norm(), 1e-12);
  }
  // The decoupling of Fig. 7: a pixel error along u at theta maps to the world direction (cos, sin) theta.
  const Eigen::Vector2d e = m.WorkspaceError(Eigen::Vector2d(310.0, 250.0), 0.4);
  EXPECT_NEAR(e.x(), 0.01 * std::cos(0.4), 1e-12);
  EXPECT_NEAR(e.y(), 0.01 * std::sin(0.4), 1e-12);
  EXPECT_DOUBLE_EQ(m.metres_per_px(), 0.001);
}

}  // namespace
}  // namespace mrvs::vision
