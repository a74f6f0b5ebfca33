#include "mrvs/pipeline/camera_server.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"

namespace mrvs::pipeline {

using Feature = mrvs::lcmt_mrvs_feature;

namespace {

double MicrosSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

CameraServer::CameraServer(const scenario::Scenario& s, const std::string& video_path)
    : s_(s),
      target_(s.target),
      camera_(s.camera),
      renderer_(s.camera, s.target.disc_radius_m, s.seed),
      extractor_(vision::MakeFeatureExtractor(s.feature, s.camera)) {
  if (!video_path.empty()) {
    // camera.mp4 at output.camera_video_width_px (the rendered frames scaled by area averaging; 0: native).
    // H.264 in 4:2:0 needs an even width and height: at the camera's own scale an odd one loses its last
    // column or row; a scaled-down video is rounded down to even sizes.
    const int native_w = s.camera.width_px, native_h = s.camera.height_px;
    const int w = s.output.camera_video_width_px > 0 ? std::min(s.output.camera_video_width_px, native_w) : native_w;
    if (w >= native_w - native_w % 2) {
      video_scale_ = 1.0;
      video_size_ = cv::Size(native_w - native_w % 2, native_h - native_h % 2);
    } else {
      video_scale_ = static_cast<double>(w - w % 2) / native_w;
      const int h = static_cast<int>(std::lround(native_h * video_scale_));
      video_size_ = cv::Size(w - w % 2, h - h % 2);
    }
    video_ = std::make_unique<io::VideoWriter>(video_path, 1.0 / s.timing.output_period_sec, video_size_);
  }
}

CameraServer::~CameraServer() {
  try {  // ServeCamera calls Finish and reports its failure; here only what is left is finalised
    Finish();
  } catch (const RunError&) {
  }
}

bool CameraServer::Dropped(int64_t seq) const { return s_.faults.Drops(seq); }

const mrvs::lcmt_mrvs_feature& CameraServer::Answer(const mrvs::lcmt_mrvs_capture_request& req) {
  if (has_last_ && req.seq == last_.seq) return last_;  // a re-request: same answer, no new frame
  if (!encoded_last_) EncodeLast();

  const Eigen::Vector2d p_WC(req.p_WC_m[0], req.p_WC_m[1]);
  const Eigen::Vector2d p_WO = target_.Position(req.t_sec);

  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat& image = renderer_.Render(p_WC, req.theta_rad, p_WO);
  image_ = &image;
  const double render_us = MicrosSince(t0);
  const vision::Feature f = extractor_->Extract(image);
  const Eigen::Vector2d uv_true = camera_.Project(p_WC, req.theta_rad, p_WO);

  mrvs::lcmt_mrvs_feature m;
  m.seq = req.seq;
  m.t_capture_sec = req.t_sec;
  m.status = f.valid ? Feature::STATUS_VALID : Feature::STATUS_NOT_FOUND;
  m.reason = f.reason;
  m.u_px = f.u_px;
  m.v_px = f.v_px;
  m.area_px = f.area_px;
  if (f.valid && Dropped(req.seq)) {
    m.status = Feature::STATUS_DROPPED;
    m.reason = "dropped (faults.drop_frames / faults.drop_every)";
  }
  m.u_true_px = uv_true.x();
  m.v_true_px = uv_true.y();
  m.p_WO_true_m[0] = p_WO.x();
  m.p_WO_true_m[1] = p_WO.y();
  m.render_time_us = render_us;
  m.extract_time_us = f.extract_time_us;
  m.encode_time_us = last_encode_us_;
  last_ = m;
  has_last_ = true;
  encoded_last_ = false;
  ++frames_;
  return last_;
}

const cv::Mat& CameraServer::last_image() const {
  MRVS_CHECK(image_ != nullptr, "no frame rendered yet");
  return *image_;
}

void CameraServer::EncodeLast() {
  if (encoded_last_) return;
  encoded_last_ = true;
  if (!video_) {
    last_encode_us_ = 0.0;
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (video_scale_ == 1.0) {
    cv::cvtColor(last_image()(cv::Rect(cv::Point(0, 0), video_size_)), annotated_, cv::COLOR_GRAY2BGR);
  } else {
    cv::resize(last_image(), scaled_, video_size_, 0, 0, cv::INTER_AREA);
    cv::cvtColor(scaled_, annotated_, cv::COLOR_GRAY2BGR);
  }
  const double k = video_scale_;  // image pixels -> video pixels (pixel centres: (u + 0.5) k - 0.5)
  auto to_video = [k](double u, double v) { return cv::Point2d((u + 0.5) * k - 0.5, (v + 0.5) * k - 0.5); };
  // True centre (camera model): green circle; detected centre: red cross; principal point: blue cross;
  // 2 px wide so that they stay visible at 640 px; a legend and the status line.
  const cv::Point2d truth = to_video(last_.u_true_px, last_.v_true_px);
  constexpr int kShift = 4;  // sub-pixel drawing: coordinates in 1/16 px
  auto fixed = [](const cv::Point2d& p) { return cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)); };
  const cv::Scalar kTrue(0, 200, 0), kDetected(0, 0, 255), kPrincipal(255, 160, 0);
  cv::circle(annotated_, fixed(truth), 9 * 16, kTrue, 2, cv::LINE_AA, kShift);
  if (last_.status == Feature::STATUS_VALID) {
    const cv::Point2d c = to_video(last_.u_px, last_.v_px);
    cv::line(annotated_, fixed(c + cv::Point2d(-12, 0)), fixed(c + cv::Point2d(12, 0)), kDetected, 2, cv::LINE_AA,
             kShift);
    cv::line(annotated_, fixed(c + cv::Point2d(0, -12)), fixed(c + cv::Point2d(0, 12)), kDetected, 2, cv::LINE_AA,
             kShift);
  }
  // '>': a NaN or an infinity is right-aligned too (fmt 9 left-aligns them unless told).
  const std::string text = fmt::format("t = {:>6.3f} s  frame {}  {}", last_.t_capture_sec, last_.seq,
                                       last_.status == Feature::STATUS_VALID ? "feature ok" : last_.reason);
  cv::putText(annotated_, text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  cv::putText(annotated_, text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  const cv::Point2d pp = to_video(s_.camera.principal_point_px[0], s_.camera.principal_point_px[1]);
  cv::drawMarker(annotated_, cv::Point(cvRound(pp.x), cvRound(pp.y)), kPrincipal, cv::MARKER_CROSS, 14, 2);
  // Legend, bottom left.
  const int y0 = annotated_.rows - 54;
  cv::rectangle(annotated_, {4, y0 - 4}, {214, annotated_.rows - 4}, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::line(annotated_, {10, y0 + 8}, {24, y0 + 8}, kDetected, 2, cv::LINE_AA);
  cv::line(annotated_, {17, y0 + 1}, {17, y0 + 15}, kDetected, 2, cv::LINE_AA);
  cv::putText(annotated_, "detected centre", {32, y0 + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  cv::circle(annotated_, {17, y0 + 24}, 6, kTrue, 2, cv::LINE_AA);
  cv::putText(annotated_, "true centre (camera model)", {32, y0 + 28}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
              cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::drawMarker(annotated_, {17, y0 + 40}, kPrincipal, cv::MARKER_CROSS, 12, 2);
  cv::putText(annotated_, "principal point", {32, y0 + 44}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  video_->Write(annotated_);
  last_encode_us_ = MicrosSince(t0);
}

void CameraServer::DrainVideo() {
  if (video_) video_->Drain();
}

void CameraServer::Finish() {
  if (!encoded_last_) EncodeLast();
  if (video_) video_->Close();
}

}  // namespace mrvs::pipeline
