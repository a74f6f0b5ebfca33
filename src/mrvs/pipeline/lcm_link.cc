#include "mrvs/pipeline/lcm_link.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/pipeline/lcm_link_detail.h"
#include "mrvs/pipeline/signals.h"

namespace mrvs::pipeline {

namespace {

using namespace link_detail;  // NOLINT(build/namespaces): the two sides' shared helpers
using Feature = mrvs::lcmt_mrvs_feature;

constexpr double kMismatchGraceSec = 1.0;  // after a MISMATCH, how long a matching camera may still accept

bool Finite(std::initializer_list<double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

std::string CheckFeatureAnswer(const mrvs::lcmt_mrvs_feature& m, const mrvs::lcmt_mrvs_capture_request& request,
                               const vision::CameraParams& camera) {
  // The values as FormatDouble writes them: fmt's "{}" differs for some (0.0001 for 1e-04, 100000 for 1e+05).
  if (m.status != Feature::STATUS_VALID && m.status != Feature::STATUS_NOT_FOUND && m.status != Feature::STATUS_DROPPED)
    return fmt::format("status = {}", m.status);
  if (m.t_capture_sec != request.t_sec)
    return fmt::format("t_capture_sec = {} for a request at {}", FormatDouble(m.t_capture_sec),
                       FormatDouble(request.t_sec));
  if (!Finite({m.u_true_px, m.v_true_px, m.p_WO_true_m[0], m.p_WO_true_m[1]}))
    return "a true centre or position that is not finite";
  for (double us : {m.render_time_us, m.extract_time_us, m.encode_time_us})
    if (!(us >= 0.0 && us < 1e9)) return fmt::format("a stage time of {} us", FormatDouble(us));
  if (m.status == Feature::STATUS_VALID) {
    if (!Finite({m.u_px, m.v_px, m.area_px}))
      return fmt::format("u_px = {}, v_px = {}, area_px = {}", FormatDouble(m.u_px), FormatDouble(m.v_px),
                         FormatDouble(m.area_px));
    if (m.u_px < -0.5 || m.u_px > camera.width_px - 0.5 || m.v_px < -0.5 || m.v_px > camera.height_px - 0.5)
      return fmt::format("centre ({}, {}) px outside the {} x {} image", FormatDouble(m.u_px), FormatDouble(m.v_px),
                         camera.width_px, camera.height_px);
    if (m.area_px <= 0.0) return "area_px = " + FormatDouble(m.area_px);
  }
  return "";
}

std::string CheckCaptureRequest(const mrvs::lcmt_mrvs_capture_request& m, int64_t last_seq,
                                const scenario::Scenario& s) {
  if (m.seq != last_seq && m.seq != last_seq + 1) return fmt::format("seq {} after {}", m.seq, last_seq);
  if (m.attempt < 0) return fmt::format("attempt {}", m.attempt);
  if (m.t_sec != static_cast<double>(m.seq) * s.timing.output_period_sec)  // as the controller computes it
    return fmt::format("t_sec = {} for frame {}", FormatDouble(m.t_sec), m.seq);
  if (!Finite({m.p_WC_m[0], m.p_WC_m[1], m.theta_rad})) return "a camera pose that is not finite";
  const double reach = s.arm.link_lengths_m[0] + s.arm.link_lengths_m[1];
  if (std::hypot(m.p_WC_m[0], m.p_WC_m[1]) > reach * (1 + 1e-9))  // relative slack: rounding of p_WC
    return "camera position beyond the arm's reach of " + FormatDouble(reach) + " m";
  if (m.depth_m != s.camera.depth_m) return "depth_m = " + FormatDouble(m.depth_m);
  return "";
}

CaptureRequestGate::Verdict CaptureRequestGate::Classify(const mrvs::lcmt_mrvs_capture_request& m) {
  if (m.run_id != run_id_) return Verdict::kForeign;
  if (m.seq < last_seq_) return Verdict::kStale;
  if (!CheckCaptureRequest(m, last_seq_, s_).empty()) {
    ++unsound_;
    return Verdict::kUnsound;
  }
  return Verdict::kAccepted;
}

// ------------------------------------------------------------------------------------------------------
// Controller side.

LcmFrameSource::LcmFrameSource(messaging::Bus& bus, const scenario::Scenario& s, std::string run_id,
                               const std::atomic<bool>* stop_requested)
    : bus_(bus),
      s_(s),
      run_id_(std::move(run_id)),
      ch_(messaging::ChannelsFor(run_id_)),
      stop_requested_(stop_requested) {
  bus_.Subscribe<mrvs::lcmt_mrvs_feature>(ch_.feature, [this](const mrvs::lcmt_mrvs_feature& m) { OnFeature(m); });
  bus_.Subscribe<Control>(ch_.control, [this](const Control& m) { OnControl(m); });
  bus_.CountForeignExcept(ch_.prefix);
}

void LcmFrameSource::OnFeature(const mrvs::lcmt_mrvs_feature& m) {
  if (m.run_id != run_id_) {
    bus_.NoteForeign();
    return;
  }
  if (!waiting_ || m.seq != request_.seq || have_answer_) return;  // stale (an answer to a re-request) or unasked
  const std::string why = CheckFeatureAnswer(m, request_, s_.camera);
  if (!why.empty()) {
    ++unsound_answers_;
    if (!have_unsound_) {
      unsound_ = m;
      unsound_.status = Feature::STATUS_NOT_FOUND;
      unsound_.reason = "unsound answer: " + why;
      unsound_.u_px = unsound_.v_px = std::nan("");
      if (!Finite({unsound_.area_px})) unsound_.area_px = std::nan("");
      have_unsound_ = true;
      unsound_at_ = Clock::now();
    }
    return;
  }
  answer_ = m;
  have_answer_ = true;
}

void LcmFrameSource::OnControl(const Control& m) {
  if (m.run_id != run_id_) {
    bus_.NoteForeign();
    return;
  }
  if (m.sender != "camera") return;
  if (m.kind == Control::READY) camera_ready_ = true;
  if (m.kind == Control::DONE) {
    camera_done_ = true;
    camera_report_ = m.text;
  }
  if (m.kind == Control::ERROR) camera_error_ = m.text.empty() ? "unknown error" : m.text;
}

void LcmFrameSource::OnOffer(const Offer& m) {
  if (m.run_id != run_id_) return;  // an answer to another controller's call
  if (m.kind == Offer::ACCEPTED && accepted_by_.empty()) accepted_by_ = m.camera_id;
  if (m.kind == Offer::MISMATCH &&
      std::none_of(mismatches_.begin(), mismatches_.end(), [&](const Offer& o) { return o.camera_id == m.camera_id; }))
    mismatches_.push_back(m);
  if (m.kind == Offer::BUSY && std::find(busy_.begin(), busy_.end(), m.camera_id) == busy_.end())
    busy_.push_back(m.camera_id);
}

void LcmFrameSource::SendControl(int8_t kind, const std::string& text, double t_sec) {
  bus_.Publish(ch_.control, ControlMessage(run_id_, control_seq_++, kind, "controller", t_sec, text));
}

void LcmFrameSource::TellStop(bool error, const std::string& text, double t_sec) {
  SendControl(error ? Control::ERROR : Control::STOP, text, t_sec);
}

void LcmFrameSource::WaitForReady(double limit_sec, const std::string& what) {
  const auto t0 = Clock::now();
  auto last_ready = t0 - std::chrono::seconds(1);
  while (!camera_ready_) {
    // READY from this side says "waiting": a camera that is up already answers at once rather than at its
    // next READY (up to kReadyIntervalSec later). Repeated, as UDP can drop it.
    if (SecondsSince(last_ready) > kReadyIntervalSec) {
      SendControl(Control::READY, "", 0.0);
      last_ready = Clock::now();
    }
    if (!camera_error_.empty()) throw RunError("the camera failed: " + camera_error_);
    if (stop_requested_ && stop_requested_->load())
      throw RunError(std::string(StopReason()) + " while waiting for the camera");
    if (SecondsSince(t0) > limit_sec) throw RunError(what);
    bus_.HandleFor(kPollMs);
  }
}

void LcmFrameSource::WaitForCamera(double startup_allowance_sec) {
  const double limit = s_.pipeline.peer_timeout_sec + startup_allowance_sec;
  WaitForReady(limit, fmt::format("the camera did not start within {:.1f} s (is mrvs_camera serve --run-id {} "
                                  "running on {}?)",
                                  limit, run_id_, bus_.url_text()));
}

void LcmFrameSource::FindCamera(double startup_allowance_sec) {
  identity_ = scenario::CameraIdentityOf(s_);
  const int token = bus_.Subscribe<Offer>(messaging::kCameraOfferChannel, [this](const Offer& m) { OnOffer(m); });
  mrvs::lcmt_mrvs_camera_call call;
  call.run_id = run_id_;
  call.seq = 0;
  call.scenario = s_.name;
  call.camera_hash = identity_.hash;
  call.host = HostName();
  const double limit = s_.pipeline.peer_timeout_sec + startup_allowance_sec;
  const auto t0 = Clock::now();
  auto last_call = t0 - std::chrono::seconds(1);
  Clock::time_point first_mismatch{};
  while (accepted_by_.empty()) {
    if (stop_requested_ && stop_requested_->load())
      throw RunError(std::string(StopReason()) + " while looking for a camera");
    if (!mismatches_.empty()) {
      if (first_mismatch == Clock::time_point{}) first_mismatch = Clock::now();
      if (SecondsSince(first_mismatch) > kMismatchGraceSec || SecondsSince(t0) > limit) {
        const Offer& o = mismatches_.front();
        const std::string diff = scenario::DescribeKeyDifferences(o.keys, identity_.keys);
        throw RunError("the camera " + o.camera_id + " serves another scenario (" + o.scenario + "): camera hash " +
                       o.camera_hash + " (camera) vs " + identity_.hash +
                       " (here); differing: " + (diff.empty() ? std::string("none listed") : diff));
      }
    }
    if (SecondsSince(t0) > limit)
      throw RunError(fmt::format(
          "no camera answered on {} within {:.1f} s{} (start mrvs_camera serve --config ... on "
          "the camera host; check the multicast route and the URL's ttl)",
          bus_.url_text(), limit, busy_.empty() ? "" : fmt::format(" ({} busy with other runs)", busy_.size())));
    if (SecondsSince(last_call) > kReadyIntervalSec) {
      bus_.Publish(messaging::kCameraCallChannel, call);
      ++call.seq;
      last_call = Clock::now();
    }
    bus_.HandleFor(kPollMs);
  }
  camera_id_ = accepted_by_;
  bus_.Unsubscribe(token);
  const double left = std::max(0.0, limit - SecondsSince(t0));
  WaitForReady(left + s_.pipeline.peer_timeout_sec,
               fmt::format("the camera {} accepted the run but did not start it within {} s", camera_id_,
                           FormatDouble(s_.pipeline.peer_timeout_sec)));
}

void LcmFrameSource::Expect(const mrvs::lcmt_mrvs_capture_request& request) {
  request_ = request;
  request_.run_id = run_id_;
  waiting_ = true;
  have_answer_ = have_unsound_ = false;
}

void LcmFrameSource::Send(const mrvs::lcmt_mrvs_capture_request& request) {
  Expect(request);
  sent_at_ = Clock::now();
  bus_.Publish(ch_.capture, request_);
  sent_ahead_ = true;
}

mrvs::lcmt_mrvs_feature LcmFrameSource::Capture(const mrvs::lcmt_mrvs_capture_request& request) {
  const auto entered = Clock::now();
  // A request sent ahead counts its timeouts from when it was sent.
  const bool ahead = sent_ahead_ && waiting_ && request_.seq == request.seq;
  sent_ahead_ = false;
  const auto t0 = ahead ? sent_at_ : entered;
  if (!ahead) {
    Expect(request);
    bus_.Publish(ch_.capture, request_);
  }
  auto last_send = t0;
  while (!have_answer_) {
    if (!camera_error_.empty()) throw RunError("the camera failed: " + camera_error_);
    if (stop_requested_ && stop_requested_->load()) throw RunError(StopReason());
    if (have_unsound_ && SecondsSince(unsound_at_) > s_.pipeline.retry_interval_sec) {
      answer_ = unsound_;  // no sound answer followed: the frame is invalid, with the reason
      have_answer_ = true;
      ++unsound_frames_;
      break;
    }
    const double waited = SecondsSince(t0);
    if (waited > s_.pipeline.peer_timeout_sec)
      throw RunError(fmt::format("the camera did not answer frame {} (t = {:.3f} s) within {:.1f} s", request.seq,
                                 request.t_sec, s_.pipeline.peer_timeout_sec));
    if (SecondsSince(last_send) > s_.pipeline.retry_interval_sec) {
      ++request_.attempt;
      ++retries_;
      bus_.Publish(ch_.capture, request_);
      last_send = Clock::now();
    }
    bus_.HandleFor(kPollMs);
  }
  waiting_ = false;
  const double total_us = 1e6 * SecondsSince(t0);
  last_transport_us_ =
      ahead ? 1e6 * SecondsSince(entered) : std::max(0.0, total_us - answer_.render_time_us - answer_.extract_time_us);
  return answer_;
}

bool LcmFrameSource::Stop(bool error, const std::string& text, double t_sec, double wait_sec) {
  const auto t0 = Clock::now();
  auto last_send = t0 - std::chrono::seconds(1);
  while (!camera_done_ && SecondsSince(t0) < wait_sec) {
    if (SecondsSince(last_send) > kReadyIntervalSec * 2) {  // repeated: UDP can drop it
      SendControl(error ? Control::ERROR : Control::STOP, text, t_sec);
      last_send = Clock::now();
    }
    bus_.HandleFor(kPollMs);
  }
  return camera_done_;
}

void LcmFrameSource::Publish(mrvs::lcmt_mrvs_arm_state m) {
  m.run_id = run_id_;
  bus_.Publish(ch_.arm_state, m);
}

void LcmFrameSource::Publish(mrvs::lcmt_mrvs_input m) {
  m.run_id = run_id_;
  bus_.Publish(ch_.input, m);
}

}  // namespace mrvs::pipeline
