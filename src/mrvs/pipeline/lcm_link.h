#pragma once
// The lockstep protocol over LCM between mrvs_controller and mrvs_camera (DESIGN.md, one frame):
//   camera:     publishes READY (MRVS_CONTROL) every 100 ms until the first capture request arrives;
//   controller: waits for the camera's READY, then per frame publishes MRVS_CAPTURE {seq = i} and waits
//               for MRVS_FEATURE {seq = i}; no answer within pipeline.retry_interval_sec: the request is sent
//               again (UDP can drop either message; the camera answers a repeated seq from its cache);
//               no answer within pipeline.peer_timeout_sec: the run stops with a clear error;
//   end:        the controller publishes STOP; the camera finalises camera.mp4 and answers DONE.
// Either side publishes ERROR with the reason when it fails. Messages that do not decode are counted and
// ignored; control messages of another run (run_id) are ignored.
#include <atomic>
#include <string>

#include "mrvs/messaging/bus.h"
#include "mrvs/pipeline/camera_server.h"
#include "mrvs/pipeline/frame_source.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

class LcmFrameSource : public FrameSource {
 public:
  LcmFrameSource(messaging::Bus& bus, const scenario::PipelineParams& p, std::string run_id,
                 const std::atomic<bool>* stop_requested);
  /// Blocks until the camera is READY. RunError after peer_timeout_sec (+ start-up allowance).
  void WaitForCamera(double startup_allowance_sec);
  mrvs::lcmt_mrvs_feature Capture(const mrvs::lcmt_mrvs_capture_request& request) override;
  double last_transport_us() const override { return last_transport_us_; }
  int retries() const override { return retries_; }
  long bad_messages() const override { return static_cast<long>(bus_.bad_messages()); }
  /// Tells the camera the run is over (kind STOP, or ERROR with text) and waits up to `wait_sec` for its
  /// DONE. Returns whether DONE arrived.
  bool Stop(bool error, const std::string& text, double wait_sec);
  void Publish(const mrvs::lcmt_mrvs_arm_state& m);

 private:
  void OnFeature(const mrvs::lcmt_mrvs_feature& m);
  void OnControl(const mrvs::lcmt_mrvs_run_control& m);
  void SendControl(int8_t kind, const std::string& text);

  messaging::Bus& bus_;
  scenario::PipelineParams p_;
  std::string run_id_;
  const std::atomic<bool>* stop_requested_;
  bool camera_ready_ = false, camera_done_ = false;
  std::string camera_error_;
  bool have_answer_ = false;
  int64_t waiting_seq_ = -1;
  mrvs::lcmt_mrvs_feature answer_;
  double last_transport_us_ = 0;
  int retries_ = 0;
  int64_t control_seq_ = 0;
};

struct CameraServeResult {
  bool ok = false;
  std::string error;
  int frames = 0;
  int64_t requests = 0, repeated_requests = 0, bad_messages = 0;
};

/// The camera's side of the protocol: answers capture requests with `server` until STOP (or SIGINT via
/// `stop_requested`, or the controller going silent for peer_timeout_sec). Finalises the video, always.
CameraServeResult ServeCamera(messaging::Bus& bus, CameraServer& server, const scenario::PipelineParams& p,
                              const std::string& run_id, const std::atomic<bool>* stop_requested,
                              double startup_allowance_sec);

}  // namespace mrvs::pipeline
