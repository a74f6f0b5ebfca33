#include "mrvs/pipeline/lcm_link.h"

#include <chrono>
#include <cstdio>

#include "mrvs/common/error.h"
#include "mrvs/pipeline/signals.h"

namespace mrvs::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kReadyIntervalSec = 0.1;

mrvs::lcmt_mrvs_run_control ControlMessage(int64_t seq, int8_t kind, const char* sender, const std::string& run_id,
                                           const std::string& text) {
  mrvs::lcmt_mrvs_run_control c;
  c.seq = seq;
  c.t_sec = 0;
  c.kind = kind;
  c.sender = sender;
  c.run_id = run_id;
  c.text = text;
  return c;
}
constexpr int kPollMs = 20;

}  // namespace

LcmFrameSource::LcmFrameSource(messaging::Bus& bus, const scenario::PipelineParams& p, std::string run_id,
                               const std::atomic<bool>* stop_requested)
    : bus_(bus), p_(p), run_id_(std::move(run_id)), stop_requested_(stop_requested) {
  bus_.Subscribe<mrvs::lcmt_mrvs_feature>(messaging::kFeatureChannel,
                                          [this](const mrvs::lcmt_mrvs_feature& m) { OnFeature(m); });
  bus_.Subscribe<mrvs::lcmt_mrvs_run_control>(messaging::kControlChannel,
                                              [this](const mrvs::lcmt_mrvs_run_control& m) { OnControl(m); });
}

void LcmFrameSource::OnFeature(const mrvs::lcmt_mrvs_feature& m) {
  if (m.seq != waiting_seq_ || have_answer_) return;  // stale (an answer to a repeated request) or unasked
  answer_ = m;
  have_answer_ = true;
}

void LcmFrameSource::OnControl(const mrvs::lcmt_mrvs_run_control& m) {
  if (m.run_id != run_id_ || m.sender != "camera") return;
  if (m.kind == mrvs::lcmt_mrvs_run_control::READY) camera_ready_ = true;
  if (m.kind == mrvs::lcmt_mrvs_run_control::DONE) camera_done_ = true;
  if (m.kind == mrvs::lcmt_mrvs_run_control::ERROR) camera_error_ = m.text.empty() ? "unknown error" : m.text;
}

void LcmFrameSource::SendControl(int8_t kind, const std::string& text) {
  bus_.Publish(messaging::kControlChannel, ControlMessage(control_seq_++, kind, "controller", run_id_, text));
}

void LcmFrameSource::WaitForCamera(double startup_allowance_sec) {
  const auto t0 = Clock::now();
  const double limit = p_.peer_timeout_sec + startup_allowance_sec;
  while (!camera_ready_) {
    if (!camera_error_.empty()) throw RunError("the camera failed: " + camera_error_);
    if (stop_requested_ && stop_requested_->load()) throw RunError(std::string(StopReason()) + " while waiting for the camera");
    if (SecondsSince(t0) > limit) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "the camera did not start within %.1f s (is mrvs_camera serve running on %s?)",
                    limit, bus_.url().empty() ? "the default LCM URL" : bus_.url().c_str());
      throw RunError(buf);
    }
    bus_.HandleFor(kPollMs);
  }
}

mrvs::lcmt_mrvs_feature LcmFrameSource::Capture(const mrvs::lcmt_mrvs_capture_request& request) {
  const auto t0 = Clock::now();
  waiting_seq_ = request.seq;
  have_answer_ = false;
  mrvs::lcmt_mrvs_capture_request req = request;
  bus_.Publish(messaging::kCaptureChannel, req);
  auto last_send = t0;
  while (!have_answer_) {
    if (!camera_error_.empty()) throw RunError("the camera failed: " + camera_error_);
    if (stop_requested_ && stop_requested_->load()) throw RunError(StopReason());
    const double waited = SecondsSince(t0);
    if (waited > p_.peer_timeout_sec) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "the camera did not answer frame %lld (t = %.3f s) within %.1f s",
                    static_cast<long long>(request.seq), request.t_sec, p_.peer_timeout_sec);
      throw RunError(buf);
    }
    if (SecondsSince(last_send) > p_.retry_interval_sec) {
      ++req.attempt;
      ++retries_;
      bus_.Publish(messaging::kCaptureChannel, req);
      last_send = Clock::now();
    }
    bus_.HandleFor(kPollMs);
  }
  const double total_us = 1e6 * SecondsSince(t0);
  last_transport_us_ = std::max(0.0, total_us - answer_.render_time_us - answer_.extract_time_us);
  return answer_;
}

bool LcmFrameSource::Stop(bool error, const std::string& text, double wait_sec) {
  const auto t0 = Clock::now();
  auto last_send = t0 - std::chrono::seconds(1);
  while (!camera_done_ && SecondsSince(t0) < wait_sec) {
    if (SecondsSince(last_send) > kReadyIntervalSec * 2) {  // repeated: UDP can drop it
      SendControl(error ? mrvs::lcmt_mrvs_run_control::ERROR : mrvs::lcmt_mrvs_run_control::STOP, text);
      last_send = Clock::now();
    }
    bus_.HandleFor(kPollMs);
  }
  return camera_done_;
}

void LcmFrameSource::Publish(const mrvs::lcmt_mrvs_arm_state& m) { bus_.Publish(messaging::kArmStateChannel, m); }

CameraServeResult ServeCamera(messaging::Bus& bus, CameraServer& server, const scenario::PipelineParams& p,
                              const std::string& run_id, const std::atomic<bool>* stop_requested,
                              double startup_allowance_sec) {
  CameraServeResult r;
  bool started = false, stop = false;
  std::string controller_error;
  bool have_request = false;
  mrvs::lcmt_mrvs_capture_request request;
  int64_t last_seq = -1;
  bus.Subscribe<mrvs::lcmt_mrvs_capture_request>(messaging::kCaptureChannel,
                                                 [&](const mrvs::lcmt_mrvs_capture_request& m) {
                                                   request = m;
                                                   have_request = true;
                                                 });
  bus.Subscribe<mrvs::lcmt_mrvs_run_control>(messaging::kControlChannel, [&](const mrvs::lcmt_mrvs_run_control& m) {
    if (m.run_id != run_id || m.sender == "camera") return;
    if (m.kind == mrvs::lcmt_mrvs_run_control::STOP) stop = true;
    if (m.kind == mrvs::lcmt_mrvs_run_control::ERROR) {
      stop = true;
      controller_error = m.text;
    }
  });
  int64_t control_seq = 0;
  auto send = [&](int8_t kind, const std::string& text) {
    bus.Publish(messaging::kControlChannel, ControlMessage(control_seq++, kind, "camera", run_id, text));
  };

  auto last_heard = Clock::now();
  auto last_ready = Clock::now() - std::chrono::seconds(1);
  try {
    while (!stop) {
      if (stop_requested && stop_requested->load()) throw RunError(StopReason());
      if (!started && SecondsSince(last_ready) > kReadyIntervalSec) {
        send(mrvs::lcmt_mrvs_run_control::READY, "");
        last_ready = Clock::now();
      }
      bus.HandleFor(kPollMs);
      if (have_request) {
        have_request = false;
        started = true;
        last_heard = Clock::now();
        ++r.requests;
        if (request.seq == last_seq) ++r.repeated_requests;
        const mrvs::lcmt_mrvs_feature& answer = server.Answer(request);
        bus.Publish(messaging::kFeatureChannel, answer);
        last_seq = request.seq;
        server.EncodeLast();  // after answering, while the controller simulates the frame
        continue;
      }
      const double silent = SecondsSince(last_heard);
      const double limit = started ? p.peer_timeout_sec : p.peer_timeout_sec + startup_allowance_sec;
      if (silent > limit) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), "the controller sent no capture request for %.1f s%s", silent,
                      started ? " (did mrvs_controller stop?)" : " after start-up (is mrvs_controller running?)");
        throw RunError(buf);
      }
    }
    server.Finish();
    r.ok = true;
    send(mrvs::lcmt_mrvs_run_control::DONE, "");
  } catch (const RunError& e) {
    server.Finish();
    r.error = e.what();
    try {
      send(mrvs::lcmt_mrvs_run_control::ERROR, r.error);
    } catch (const RunError&) {
    }
  }
  r.frames = server.frames_rendered();
  r.bad_messages = bus.bad_messages();
  (void)controller_error;
  return r;
}

}  // namespace mrvs::pipeline
