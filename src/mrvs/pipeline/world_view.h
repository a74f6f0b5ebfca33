#pragma once
// The top view of world.mp4, drawn with OpenCV: the arm's links, the camera's field of view on the target
// plane, the target and its path, the camera centre's trail, and a running trace of the error |e| below.
#include <deque>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

struct WorldFrame {
  double t_sec = 0;
  Eigen::Vector2d q_rad = Eigen::Vector2d::Zero();
  Eigen::Vector2d p_WC_m = Eigen::Vector2d::Zero(), p_WO_m = Eigen::Vector2d::Zero();
  double theta_rad = 0;
  bool feature_valid = false;
  bool switched = false;
};

class WorldView {
 public:
  static constexpr int kWidth = 640;
  static constexpr int kHeight = 480;
  explicit WorldView(const scenario::Scenario& s);
  /// Appends one error sample to the trace (call every arm step or every few).
  void AddError(double t_sec, double e_norm_m);
  /// Draws one frame (BGR, kWidth x kHeight, reused buffer).
  const cv::Mat& Draw(const WorldFrame& f);

 private:
  cv::Point ToPixel(const Eigen::Vector2d& p_W) const;  // fixed point, 4 fractional bits
  void DrawStatic();

  const scenario::Scenario& s_;
  std::vector<Eigen::Vector2d> path_;  // one period of the target path
  Eigen::Vector2d origin_m_;           // world point at the view's top-left
  double px_per_m_;
  std::deque<std::pair<double, double>> trace_;  // (t, |e|) of the last trace window
  std::deque<Eigen::Vector2d> trail_;
  double trace_max_m_ = 1e-3;
  cv::Mat image_;
  cv::Mat static_;   // what every frame shows alike (DrawStatic)
  cv::Rect legend_;  // the legend's opaque box in it
};

}  // namespace mrvs::pipeline
