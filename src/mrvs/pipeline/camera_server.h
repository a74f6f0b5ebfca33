#pragma once
// The camera side of the pipeline (mrvs_camera serve): owns the target trajectory p_WO(t), the camera
// model, the OSMesa renderer and the feature extractor. For each capture request (t, p_WC, theta) it
// renders the image the camera sees, extracts the feature point and answers; it writes camera.mp4 with
// the detected centre (red cross) and the true centre from the camera model (green circle) drawn on.
//
// Faults from the scenario (faults.drop_frames, faults.drop_every) withhold the measurement of those
// frames: the answer says valid = false, reason "dropped (faults...)".
#include <memory>
#include <optional>
#include <string>

#include "mrvs/io/video.h"
#include "mrvs/messaging/messages.h"
#include "mrvs/pipeline/frame_source.h"
#include "mrvs/render/scene_renderer.h"
#include "mrvs/scenario/scenario.h"
#include "mrvs/scenario/target.h"
#include "mrvs/vision/camera_model.h"
#include "mrvs/vision/feature.h"

namespace mrvs::pipeline {

class CameraServer {
 public:
  /// `video_path` empty: no video. `renderer`: one to reuse (SceneRenderer::Reset to this scenario's
  /// camera, disc and seed) instead of a new one.
  CameraServer(const scenario::Scenario& s, const std::string& video_path,
               std::unique_ptr<render::SceneRenderer> renderer = nullptr);
  ~CameraServer();

  /// Renders and extracts the frame of `request`; the same seq asked again gets the same answer without
  /// rendering again (a re-request after a lost message).
  const mrvs::lcmt_mrvs_feature& Answer(const mrvs::lcmt_mrvs_capture_request& request);
  /// Hands the last answered frame to camera.mp4's writer (called after the answer is sent): a copy of the
  /// image; its annotation and encoding run on the writer's thread. Sets the answer's encode time (the
  /// hand-over) for the next frame.
  void EncodeLast();
  /// Waits until the encoder has taken every frame written so far (to time encoding as a whole stage).
  void DrainVideo();
  /// Finalises the video (idempotent).
  void Finish();

  int frames_rendered() const { return frames_; }
  /// The renderer, for the next run's server (this one renders no more).
  std::unique_ptr<render::SceneRenderer> TakeRenderer() { return std::move(renderer_); }
  const cv::Mat& last_image() const;

 private:
  bool Dropped(int64_t seq) const;

  const scenario::Scenario& s_;
  scenario::TargetTrajectory target_;
  vision::CameraModel camera_;
  std::unique_ptr<vision::FeatureExtractor> extractor_;
  // Made last in the constructor: what comes before it runs while libOSMesa may still be loading
  // (render/osmesa_library.h).
  std::unique_ptr<render::SceneRenderer> renderer_;
  std::unique_ptr<io::VideoWriter> video_;
  mrvs::lcmt_mrvs_feature last_;
  bool has_last_ = false;
  bool encoded_last_ = true;
  double last_encode_us_ = 0.0;
  int frames_ = 0;
  const cv::Mat* image_ = nullptr;                                 // the renderer's buffer of the last frame
  std::shared_ptr<cv::Mat> scaled_ = std::make_shared<cv::Mat>();  // the video writer thread's scratch
  cv::Size video_size_;
  double video_scale_ = 1.0;
};

}  // namespace mrvs::pipeline
