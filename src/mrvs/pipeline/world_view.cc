#include "mrvs/pipeline/world_view.h"

#include <cmath>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "mrvs/control/params.h"
#include "mrvs/scenario/target.h"

namespace mrvs::pipeline {

namespace {
constexpr int kShift = 4;          // sub-pixel drawing
constexpr int kTraceHeight = 120;  // px, bottom panel
constexpr double kTraceWindowSec = 3.0;
const cv::Scalar kBg(250, 250, 250), kGrid(225, 225, 225), kLink(90, 60, 30), kJoint(40, 40, 40), kFov(230, 150, 40),
    kTarget(30, 30, 200), kPath(150, 150, 230), kCamera(40, 160, 40), kText(30, 30, 30), kGridText(120, 120, 120);
}  // namespace

WorldView::WorldView(const scenario::Scenario& s) : s_(s), image_(kHeight, kWidth, CV_8UC3) {
  scenario::TargetTrajectory traj(s.target);
  for (int i = 0; i <= 200; ++i) path_.push_back(traj.Position(s.target.period_sec * i / 200.0));
  // Fit the base, the target path and the camera footprint around it into the upper panel.
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  const double fov_m = 0.5 * std::max(s.camera.width_px, s.camera.height_px) * s.camera.depth_m / s.camera.focal_px;
  for (const auto& p : path_) {
    lo = lo.cwiseMin(p - Eigen::Vector2d::Constant(fov_m));
    hi = hi.cwiseMax(p + Eigen::Vector2d::Constant(fov_m));
  }
  const double reach = s.arm.link_lengths_m[0] + s.arm.link_lengths_m[1];
  lo = lo.cwiseMax(Eigen::Vector2d::Constant(-reach));
  hi = hi.cwiseMin(Eigen::Vector2d::Constant(reach));
  const double view_h = kHeight - kTraceHeight - 20;
  px_per_m_ = std::min((kWidth - 40) / (hi.x() - lo.x()), view_h / (hi.y() - lo.y()));
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  origin_m_ = Eigen::Vector2d(centre.x() - 0.5 * kWidth / px_per_m_, centre.y() + 0.5 * (view_h + 20) / px_per_m_);
}

cv::Point WorldView::ToPixel(const Eigen::Vector2d& p) const {
  // World y points up; image rows point down.
  return cv::Point(cvRound((p.x() - origin_m_.x()) * px_per_m_ * 16),
                   cvRound((origin_m_.y() - p.y()) * px_per_m_ * 16));
}

void WorldView::AddError(double t, double e) {
  trace_.emplace_back(t, e);
  while (!trace_.empty() && trace_.front().first < t - kTraceWindowSec) trace_.pop_front();
}

// What every frame shows alike, drawn once: the background, the grid, the target's path, the axis units,
// the scale bar, the legend, the controller's name and the error panel's frame, caption and axes.
void WorldView::DrawStatic() {
  static_.create(kHeight, kWidth, CV_8UC3);
  static_.setTo(kBg);
  const int top_h = kHeight - kTraceHeight;
  // Grid every 0.1 m.
  for (double x = std::floor(origin_m_.x() * 10) / 10; x < origin_m_.x() + kWidth / px_per_m_; x += 0.1) {
    const cv::Point a = ToPixel({x, origin_m_.y()});
    cv::line(static_, {a.x, 0}, {a.x, top_h * 16}, kGrid, 1, cv::LINE_8, kShift);
  }
  for (double y = std::floor(origin_m_.y() * 10) / 10; y > origin_m_.y() - top_h / px_per_m_; y -= 0.1) {
    const cv::Point a = ToPixel({origin_m_.x(), y});
    cv::line(static_, {0, a.y}, {kWidth * 16, a.y}, kGrid, 1, cv::LINE_8, kShift);
  }
  // Target path.
  std::vector<cv::Point> path;
  for (const auto& p : path_) path.push_back(ToPixel(p));
  cv::polylines(static_, path, false, kPath, 1, cv::LINE_AA, kShift);
  // Axis units: the world coordinates of the grid lines, every 0.2 m, along the left and bottom edges.
  for (double x = std::ceil(origin_m_.x() * 5) / 5; x < origin_m_.x() + kWidth / px_per_m_; x += 0.2) {
    const cv::Point a = ToPixel({x, origin_m_.y()});
    cv::putText(static_, fmt::format("{:.1f}", std::fabs(x) < 1e-9 ? 0.0 : x), {a.x / 16 + 2, top_h - 6},
                cv::FONT_HERSHEY_SIMPLEX, 0.35, kGridText, 1, cv::LINE_AA);
  }
  for (double y = std::floor(origin_m_.y() * 5) / 5; y > origin_m_.y() - top_h / px_per_m_; y -= 0.2) {
    const cv::Point a = ToPixel({origin_m_.x(), y});
    if (a.y / 16 < 90 || a.y / 16 > top_h - 20) continue;  // clear of the text above and the x labels
    cv::putText(static_, fmt::format("{:.1f}", std::fabs(y) < 1e-9 ? 0.0 : y), {3, a.y / 16 - 3},
                cv::FONT_HERSHEY_SIMPLEX, 0.35, kGridText, 1, cv::LINE_AA);
  }
  cv::putText(static_, "world x, y [m], grid 0.1 m", {10, 58}, cv::FONT_HERSHEY_SIMPLEX, 0.38, kGridText, 1,
              cv::LINE_AA);
  // Scale bar: 0.1 m.
  {
    const int len = cvRound(0.1 * px_per_m_), x0 = 14, yb = 72;
    cv::line(static_, {x0, yb}, {x0 + len, yb}, kText, 2);
    cv::line(static_, {x0, yb - 4}, {x0, yb + 4}, kText, 1);
    cv::line(static_, {x0 + len, yb - 4}, {x0 + len, yb + 4}, kText, 1);
    cv::putText(static_, "0.1 m", {x0 + len + 6, yb + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kText, 1, cv::LINE_AA);
  }
  // Legend, in an opaque box (copied over the moving parts of each frame: it stays on top).
  {
    struct Item {
      const char* label;
      cv::Scalar colour;
      int kind;  // 0 line, 1 dot
    };
    const Item items[] = {{"target", kTarget, 1},
                          {"target path", kPath, 0},
                          {"camera field of view", kFov, 0},
                          {"camera (end effector)", kCamera, 1},
                          {"camera trail", kCamera, 0},
                          {"arm", kLink, 0}};
    const int x0 = kWidth - 170, w = 162, h = 16 * 6 + 8;
    legend_ = cv::Rect(x0, 8, w + 1, h + 1);
    cv::rectangle(static_, {x0, 8}, {x0 + w, 8 + h}, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(static_, {x0, 8}, {x0 + w, 8 + h}, kGrid, 1);
    int y = 22;
    for (const Item& it : items) {
      if (it.kind == 1)
        cv::circle(static_, {x0 + 14, y - 4}, 4, it.colour, cv::FILLED, cv::LINE_AA);
      else
        cv::line(static_, {x0 + 6, y - 4}, {x0 + 22, y - 4}, it.colour, 2, cv::LINE_AA);
      cv::putText(static_, it.label, {x0 + 30, y}, cv::FONT_HERSHEY_SIMPLEX, 0.38, kText, 1, cv::LINE_AA);
      y += 16;
    }
  }
  cv::putText(static_, control::ControllerTypeName(s_.controller.type), {10, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kText,
              1, cv::LINE_AA);
  // Error trace panel: its frame, caption and axes (0 and full scale on the left, the time span below).
  const int y0 = top_h, y1 = kHeight - 20;
  cv::rectangle(static_, {0, y0}, {kWidth - 1, kHeight - 1}, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::line(static_, {0, y0}, {kWidth, y0}, kGrid, 1);
  cv::putText(
      static_,
      fmt::format("true error |e| = |p_WO - p_WC| [mm] over the last {:.0f} s of simulated time", kTraceWindowSec),
      {10, y0 + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kText, 1, cv::LINE_AA);
  const int y_full = y1 - (y1 - y0 - 25);
  cv::line(static_, {10, y1}, {kWidth - 10, y1}, kGrid, 1);
  cv::line(static_, {10, y_full}, {kWidth - 10, y_full}, kGrid, 1);
  cv::putText(static_, "0", {kWidth - 20, y1 - 3}, cv::FONT_HERSHEY_SIMPLEX, 0.38, kGridText, 1, cv::LINE_AA);
  cv::putText(static_, fmt::format("t - {:.0f} s", kTraceWindowSec), {10, kHeight - 5}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
              kGridText, 1, cv::LINE_AA);
  cv::putText(static_, "t", {kWidth - 16, kHeight - 5}, cv::FONT_HERSHEY_SIMPLEX, 0.38, kGridText, 1, cv::LINE_AA);
}

const cv::Mat& WorldView::Draw(const WorldFrame& f) {
  // The frame is the static layer with the moving parts drawn over it (about a quarter of the time it
  // took to draw everything each frame).
  if (static_.empty()) DrawStatic();
  static_.copyTo(image_);
  const int top_h = kHeight - kTraceHeight;
  cv::Mat top = image_(cv::Rect(0, 0, kWidth, top_h));  // the top view's moving parts stay out of the panel
  cv::circle(top, ToPixel(f.p_WO_m), std::max(2 * 16, static_cast<int>(s_.target.disc_radius_m * px_per_m_ * 16)),
             kTarget, cv::FILLED, cv::LINE_AA, kShift);
  // Camera field of view on the target plane: the image corners back-projected through eq (27).
  const double c = std::cos(f.theta_rad), sn = std::sin(f.theta_rad), k = s_.camera.depth_m / s_.camera.focal_px;
  std::vector<cv::Point> fov;
  const double u0 = s_.camera.principal_point_px[0], v0 = s_.camera.principal_point_px[1];
  for (auto [u, v] : {std::pair<double, double>{0, 0},
                      {double(s_.camera.width_px), 0},
                      {double(s_.camera.width_px), double(s_.camera.height_px)},
                      {0, double(s_.camera.height_px)}}) {
    const double x = k * (u - u0), y = k * (v - v0);  // camera frame
    // p_WO - p_WC = R(theta)^T (x, y)
    fov.push_back(ToPixel(f.p_WC_m + Eigen::Vector2d(c * x - sn * y, sn * x + c * y)));
  }
  cv::polylines(top, fov, true, kFov, 2, cv::LINE_AA, kShift);
  // Camera trail.
  trail_.push_back(f.p_WC_m);
  if (trail_.size() > 50) trail_.pop_front();
  std::vector<cv::Point> trail;
  for (const auto& p : trail_) trail.push_back(ToPixel(p));
  cv::polylines(top, trail, false, kCamera, 1, cv::LINE_AA, kShift);
  // Arm.
  const double l1 = s_.arm.link_lengths_m[0];
  const Eigen::Vector2d base(0, 0), elbow(l1 * std::cos(f.q_rad[0]), l1 * std::sin(f.q_rad[0]));
  cv::line(top, ToPixel(base), ToPixel(elbow), kLink, 6, cv::LINE_AA, kShift);
  cv::line(top, ToPixel(elbow), ToPixel(f.p_WC_m), kLink, 4, cv::LINE_AA, kShift);
  cv::circle(top, ToPixel(base), 7 * 16, kJoint, cv::FILLED, cv::LINE_AA, kShift);
  cv::circle(top, ToPixel(elbow), 5 * 16, kJoint, cv::FILLED, cv::LINE_AA, kShift);
  cv::circle(top, ToPixel(f.p_WC_m), 4 * 16, kCamera, cv::FILLED, cv::LINE_AA, kShift);
  static_(legend_).copyTo(image_(legend_));
  // Text.
  const double e = (f.p_WO_m - f.p_WC_m).norm();
  // '>': a NaN or an infinity is right-aligned too (fmt 9 left-aligns them unless told).
  cv::putText(image_,
              fmt::format("t = {:>6.3f} s  |e| = {:>7.3f} mm{}{}", f.t_sec, 1e3 * e,
                          f.feature_valid ? "" : "  (no feature)", f.switched ? "  (switched)" : ""),
              {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kText, 1, cv::LINE_AA);
  // Error trace.
  const int y0 = top_h, y1 = kHeight - 20;
  trace_max_m_ = 1e-4;  // full scale: the largest |e| in the window (at least 0.1 mm)
  for (const auto& [t, v] : trace_) trace_max_m_ = std::max(trace_max_m_, v);
  if (trace_.size() >= 2) {
    std::vector<cv::Point> pts;
    const double t_end = trace_.back().first;
    for (const auto& [t, v] : trace_) {
      const double xf = (t - (t_end - kTraceWindowSec)) / kTraceWindowSec;
      pts.emplace_back(cvRound((10 + xf * (kWidth - 20)) * 16), cvRound((y1 - v / trace_max_m_ * (y1 - y0 - 25)) * 16));
    }
    cv::polylines(image_, pts, false, kTarget, 1, cv::LINE_AA, kShift);
  }
  const int y_full = y1 - (y1 - y0 - 25);
  cv::putText(image_, fmt::format("{:.3g} mm", 1e3 * trace_max_m_), {kWidth - 90, y_full + 12},
              cv::FONT_HERSHEY_SIMPLEX, 0.38, kGridText, 1, cv::LINE_AA);
  return image_;
}

}  // namespace mrvs::pipeline
