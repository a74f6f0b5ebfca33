#pragma once
// The lockstep protocol over LCM between mrvs_controller and mrvs_camera, on the run's own channels
// (messaging/channels.h: MRVS_<run>_CAPTURE, _FEATURE, _CONTROL, _ARM_STATE):
//   start-up:   the camera publishes READY every 100 ms until the first capture request arrives; the
//               controller waits for it. A camera started for the run (mrvs_run) has the run id on its
//               command line; a camera that runs elsewhere (mrvs_camera serve without --run-id) is found
//               on MRVS_CAMERA_CALL / MRVS_CAMERA_OFFER: the controller calls with its run id and the
//               hash of its scenario's camera-relevant part, a free camera with the same hash accepts,
//               one with another hash answers MISMATCH with its values, a busy one BUSY;
//   per frame:  the controller publishes a capture request {seq = i} and waits for the feature answer
//               {seq = i}; no answer within pipeline.retry_interval_sec: the request is sent again (UDP can
//               drop either message; the camera answers a repeated seq from its cache); no answer within
//               pipeline.peer_timeout_sec: the run stops with a clear error;
//   end:        the controller publishes STOP; the camera finalises camera.mp4 and answers DONE with its
//               summary (JSON) as the text.
// Either side publishes ERROR with the reason when it fails. Messages that do not decode are counted per
// channel and ignored; messages of other runs are counted as foreign and ignored; messages of this run
// whose values are unsound (not finite, out of range, out of sequence) are counted and never used.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/pipeline/frame_source.h"
#include "mrvs/scenario/camera_identity.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

/// Why a feature answer to `request` cannot be used ("" when it is sound): values not finite, a valid
/// centre outside the image, another capture time, an unknown validity flag.
std::string CheckFeatureAnswer(const mrvs::lcmt_mrvs_feature& m, const mrvs::lcmt_mrvs_capture_request& request,
                               const vision::CameraParams& camera);
/// Why the camera must not render `request` ("" when it is sound), given the last seq it rendered (-1
/// before the first): seq neither the last one (a re-request) nor the next, t_sec not seq Ty, a pose
/// not finite or beyond the arm's reach, another depth.
std::string CheckCaptureRequest(const mrvs::lcmt_mrvs_capture_request& m, int64_t last_seq,
                                const scenario::Scenario& s);

/// The camera's door for capture requests of one run (ServeCamera): decides what to do with each one
/// that decoded, and counts what it refuses.
class CaptureRequestGate {
 public:
  enum class Verdict { kForeign, kStale, kUnsound, kAccepted };
  CaptureRequestGate(const scenario::Scenario& s, std::string run_id) : s_(s), run_id_(std::move(run_id)) {}
  /// kForeign: another run's; kStale: a late re-request of a frame answered before the last one;
  /// kUnsound: CheckCaptureRequest refuses it; kAccepted: render and answer it, then call Answered.
  Verdict Classify(const mrvs::lcmt_mrvs_capture_request& m);
  void Answered(int64_t seq) { last_seq_ = seq; }
  int64_t last_seq() const { return last_seq_; }
  int64_t unsound() const { return unsound_; }

 private:
  const scenario::Scenario& s_;
  std::string run_id_;
  int64_t last_seq_ = -1;
  int64_t unsound_ = 0;
};

class LcmFrameSource : public FrameSource {
 public:
  LcmFrameSource(messaging::Bus& bus, const scenario::Scenario& s, std::string run_id,
                 const std::atomic<bool>* stop_requested);
  /// The camera started for this run (same run id): blocks until it is READY. RunError after
  /// peer_timeout_sec (+ start-up allowance).
  void WaitForCamera(double startup_allowance_sec);
  /// The camera runs elsewhere: calls for a free camera with the same camera-relevant scenario, then
  /// waits for its READY. RunError when none accepts within peer_timeout_sec (+ allowance), naming both
  /// hashes and the differing keys when only cameras of another scenario answered.
  void FindCamera(double startup_allowance_sec);
  mrvs::lcmt_mrvs_feature Capture(const mrvs::lcmt_mrvs_capture_request& request) override;
  void Send(const mrvs::lcmt_mrvs_capture_request& request) override;
  double last_transport_us() const override { return last_transport_us_; }
  int retries() const override { return retries_; }
  long bad_messages() const override { return static_cast<long>(bus_.bad_messages()); }
  std::map<std::string, int64_t> bad_messages_by_channel() const override { return bus_.bad_messages_by_channel(); }
  int64_t foreign_messages() const override { return bus_.foreign_messages(); }
  int64_t unsound_answers() const override { return unsound_answers_; }
  int64_t unsound_frames() const override { return unsound_frames_; }
  /// Tells the camera the run is over (kind STOP, or ERROR with text) at simulated time t_sec and waits
  /// up to `wait_sec` for its DONE. Returns whether DONE arrived.
  bool Stop(bool error, const std::string& text, double t_sec, double wait_sec);
  /// The first message of Stop, sent now without waiting: the camera finishes its files (camera.mp4's
  /// last frames) while this process finishes its own; Stop later repeats it (UDP can drop it) and waits.
  void TellStop(bool error, const std::string& text, double t_sec);
  void Publish(mrvs::lcmt_mrvs_arm_state m);
  void Publish(mrvs::lcmt_mrvs_input m);

  const std::string& run_id() const { return run_id_; }
  const messaging::RunChannels& channels() const { return ch_; }
  /// The first half of Capture: from now on, answers to `request` are taken (neither sending it nor
  /// blocking; the bus's HandleFor delivers them). `answered()` says whether a sound answer arrived,
  /// `answer()` is it. For tests and fuzzing, which drive the bus themselves.
  void Expect(const mrvs::lcmt_mrvs_capture_request& request);
  bool answered() const { return have_answer_; }
  const mrvs::lcmt_mrvs_feature& answer() const { return answer_; }
  /// The camera's summary (JSON text of its DONE), "" before DONE.
  const std::string& camera_report() const { return camera_report_; }
  /// The camera that serves the run ("host:pid" of a camera found with FindCamera, else "").
  const std::string& camera_id() const { return camera_id_; }

 private:
  void OnFeature(const mrvs::lcmt_mrvs_feature& m);
  void OnControl(const mrvs::lcmt_mrvs_run_control& m);
  void OnOffer(const mrvs::lcmt_mrvs_camera_offer& m);
  void SendControl(int8_t kind, const std::string& text, double t_sec);
  void WaitForReady(double limit_sec, const std::string& what);

  messaging::Bus& bus_;
  const scenario::Scenario& s_;
  std::string run_id_;
  messaging::RunChannels ch_;
  const std::atomic<bool>* stop_requested_;
  bool camera_ready_ = false, camera_done_ = false;
  std::string camera_error_, camera_report_, camera_id_;
  // The frame being waited for.
  mrvs::lcmt_mrvs_capture_request request_;
  bool waiting_ = false, have_answer_ = false, have_unsound_ = false;
  bool sent_ahead_ = false;  // request_ was published by Send, at sent_at_
  std::chrono::steady_clock::time_point sent_at_;
  mrvs::lcmt_mrvs_feature answer_, unsound_;
  std::chrono::steady_clock::time_point unsound_at_;
  double last_transport_us_ = 0;
  int retries_ = 0;
  int64_t unsound_answers_ = 0, unsound_frames_ = 0;
  int64_t control_seq_ = 0;
  // Camera discovery.
  scenario::CameraIdentity identity_;
  std::string accepted_by_;
  std::vector<mrvs::lcmt_mrvs_camera_offer> mismatches_;
  std::vector<std::string> busy_;
};

}  // namespace mrvs::pipeline
