#include "mrvs/pipeline/camera_server.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"
#include "mrvs/io/image_scale.h"

namespace mrvs::pipeline {

using Feature = mrvs::lcmt_mrvs_feature;

namespace {

double MicrosSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

CameraServer::CameraServer(const scenario::Scenario& s, const std::string& video_path,
                           std::unique_ptr<render::SceneRenderer> renderer)
    : s_(s), target_(s.target), camera_(s.camera), extractor_(vision::MakeFeatureExtractor(s.feature, s.camera)) {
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
  if (renderer) {
    renderer->Reset(s.camera, s.target.disc_radius_m, s.seed);
    renderer_ = std::move(renderer);
  } else {
    renderer_ = std::make_unique<render::SceneRenderer>(s.camera, s.target.disc_radius_m, s.seed);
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
  const cv::Mat& image = renderer_->Render(p_WC, req.theta_rad, p_WO);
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

namespace {

// camera.mp4's frame: the camera image (scaled to the video's size when it is larger), in colour, with the
// true centre (camera model) as a green circle, the detected centre as a red cross, the principal point as
// a blue cross (2 px wide so that they stay visible at 640 px), a legend and the status line.
struct Annotation {
  double scale = 1.0;  // image pixels -> video pixels (pixel centres: (u + 0.5) k - 0.5)
  cv::Size video_size;
  double u_true = 0, v_true = 0, u = 0, v = 0, t_sec = 0, u_pp = 0, v_pp = 0;
  int64_t seq = 0;
  bool valid = false;
  std::string reason;
};

void Annotate(const cv::Mat& image, const Annotation& a, cv::Mat& scaled, cv::Mat& out) {
  if (a.scale == 1.0) {
    cv::cvtColor(image(cv::Rect(cv::Point(0, 0), a.video_size)), out, cv::COLOR_GRAY2BGR);
  } else {
    io::AreaDownscale(image, a.video_size, scaled);
    cv::cvtColor(scaled, out, cv::COLOR_GRAY2BGR);
  }
  const double k = a.scale;
  auto to_video = [k](double u, double v) { return cv::Point2d((u + 0.5) * k - 0.5, (v + 0.5) * k - 0.5); };
  const cv::Point2d truth = to_video(a.u_true, a.v_true);
  constexpr int kShift = 4;  // sub-pixel drawing: coordinates in 1/16 px
  auto fixed = [](const cv::Point2d& p) { return cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)); };
  const cv::Scalar kTrue(0, 200, 0), kDetected(0, 0, 255), kPrincipal(255, 160, 0);
  cv::circle(out, fixed(truth), 9 * 16, kTrue, 2, cv::LINE_AA, kShift);
  if (a.valid) {
    const cv::Point2d c = to_video(a.u, a.v);
    cv::line(out, fixed(c + cv::Point2d(-12, 0)), fixed(c + cv::Point2d(12, 0)), kDetected, 2, cv::LINE_AA, kShift);
    cv::line(out, fixed(c + cv::Point2d(0, -12)), fixed(c + cv::Point2d(0, 12)), kDetected, 2, cv::LINE_AA, kShift);
  }
  // '>': a NaN or an infinity is right-aligned too (fmt 9 left-aligns them unless told).
  const std::string text =
      fmt::format("t = {:>6.3f} s  frame {}  {}", a.t_sec, a.seq, a.valid ? "feature ok" : a.reason);
  cv::putText(out, text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  cv::putText(out, text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  const cv::Point2d pp = to_video(a.u_pp, a.v_pp);
  cv::drawMarker(out, cv::Point(cvRound(pp.x), cvRound(pp.y)), kPrincipal, cv::MARKER_CROSS, 14, 2);
  // Legend, bottom left.
  const int y0 = out.rows - 54;
  cv::rectangle(out, {4, y0 - 4}, {214, out.rows - 4}, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::line(out, {10, y0 + 8}, {24, y0 + 8}, kDetected, 2, cv::LINE_AA);
  cv::line(out, {17, y0 + 1}, {17, y0 + 15}, kDetected, 2, cv::LINE_AA);
  cv::putText(out, "detected centre", {32, y0 + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  cv::circle(out, {17, y0 + 24}, 6, kTrue, 2, cv::LINE_AA);
  cv::putText(out, "true centre (camera model)", {32, y0 + 28}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(20, 20, 20),
              1, cv::LINE_AA);
  cv::drawMarker(out, {17, y0 + 40}, kPrincipal, cv::MARKER_CROSS, 12, 2);
  cv::putText(out, "principal point", {32, y0 + 44}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
}

}  // namespace

void CameraServer::EncodeLast() {
  if (encoded_last_) return;
  encoded_last_ = true;
  if (!video_) {
    last_encode_us_ = 0.0;
    return;
  }
  // The camera hands over a copy of its image and what to draw on it; the scaling, the colour and the
  // drawing run on the video's writer thread, beside the next frames (not in front of the next request).
  const auto t0 = std::chrono::steady_clock::now();
  Annotation a;
  a.scale = video_scale_;
  a.video_size = video_size_;
  a.u_true = last_.u_true_px;
  a.v_true = last_.v_true_px;
  a.u = last_.u_px;
  a.v = last_.v_px;
  a.t_sec = last_.t_capture_sec;
  a.u_pp = s_.camera.principal_point_px[0];
  a.v_pp = s_.camera.principal_point_px[1];
  a.seq = last_.seq;
  a.valid = last_.status == Feature::STATUS_VALID;
  a.reason = last_.reason;
  std::shared_ptr<cv::Mat> scaled = scaled_;  // the writer thread's, reused from frame to frame
  video_->Write(last_image(),
                [a = std::move(a), scaled](const cv::Mat& image, cv::Mat& bgr) { Annotate(image, a, *scaled, bgr); });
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
