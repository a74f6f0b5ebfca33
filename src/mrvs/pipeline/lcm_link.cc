#include "mrvs/pipeline/lcm_link.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/io/json.h"
#include "mrvs/pipeline/signals.h"

namespace mrvs::pipeline {

namespace {

using Clock = std::chrono::steady_clock;
using Control = mrvs::lcmt_mrvs_run_control;
using Offer = mrvs::lcmt_mrvs_camera_offer;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kReadyIntervalSec = 0.1;  // READY and camera calls are repeated this often
constexpr double kMismatchGraceSec = 1.0;  // after a MISMATCH, how long a matching camera may still accept
constexpr int kPollMs = 20;

Control ControlMessage(const std::string& run_id, int64_t seq, int8_t kind, const char* sender, double t_sec,
                       const std::string& text) {
  Control c;
  c.run_id = run_id;
  c.seq = seq;
  c.t_sec = t_sec;
  c.kind = kind;
  c.sender = sender;
  c.text = text;
  return c;
}

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown-host";
  return buf;
}

bool Finite(std::initializer_list<double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

std::string CheckFeatureAnswer(const mrvs::lcmt_mrvs_feature& m, const mrvs::lcmt_mrvs_capture_request& request,
                               const vision::CameraParams& camera) {
  if (m.valid != 0 && m.valid != 1) return "valid = " + std::to_string(m.valid);
  if (m.t_capture_sec != request.t_sec)
    return "t_capture_sec = " + FormatDouble(m.t_capture_sec) + " for a request at " + FormatDouble(request.t_sec);
  if (!Finite({m.u_true_px, m.v_true_px, m.p_WO_true_m[0], m.p_WO_true_m[1]}))
    return "a true centre or position that is not finite";
  for (double us : {m.render_time_us, m.extract_time_us, m.encode_time_us})
    if (!(us >= 0.0 && us < 1e9)) return "a stage time of " + FormatDouble(us) + " us";
  if (m.valid) {
    if (!Finite({m.u_px, m.v_px, m.area_px}))
      return "u_px = " + FormatDouble(m.u_px) + ", v_px = " + FormatDouble(m.v_px) +
             ", area_px = " + FormatDouble(m.area_px);
    if (m.u_px < -0.5 || m.u_px > camera.width_px - 0.5 || m.v_px < -0.5 || m.v_px > camera.height_px - 0.5)
      return "centre (" + FormatDouble(m.u_px) + ", " + FormatDouble(m.v_px) + ") px outside the " +
             std::to_string(camera.width_px) + " x " + std::to_string(camera.height_px) + " image";
    if (m.area_px <= 0.0) return "area_px = " + FormatDouble(m.area_px);
  }
  return "";
}

std::string CheckCaptureRequest(const mrvs::lcmt_mrvs_capture_request& m, int64_t last_seq,
                                const scenario::Scenario& s) {
  if (m.seq != last_seq && m.seq != last_seq + 1)
    return "seq " + std::to_string(m.seq) + " after " + std::to_string(last_seq);
  if (m.attempt < 0) return "attempt " + std::to_string(m.attempt);
  if (m.t_sec != static_cast<double>(m.seq) * s.timing.output_period_sec)  // as the controller computes it
    return "t_sec = " + FormatDouble(m.t_sec) + " for frame " + std::to_string(m.seq);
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
      unsound_.valid = false;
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

void LcmFrameSource::WaitForReady(double limit_sec, const std::string& what) {
  const auto t0 = Clock::now();
  while (!camera_ready_) {
    if (!camera_error_.empty()) throw RunError("the camera failed: " + camera_error_);
    if (stop_requested_ && stop_requested_->load())
      throw RunError(std::string(StopReason()) + " while waiting for the camera");
    if (SecondsSince(t0) > limit_sec) throw RunError(what);
    bus_.HandleFor(kPollMs);
  }
}

void LcmFrameSource::WaitForCamera(double startup_allowance_sec) {
  const double limit = s_.pipeline.peer_timeout_sec + startup_allowance_sec;
  char buf[240];
  std::snprintf(buf, sizeof(buf),
                "the camera did not start within %.1f s (is mrvs_camera serve --run-id %s running on %s?)", limit,
                run_id_.c_str(), bus_.url_text().c_str());
  WaitForReady(limit, buf);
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
    if (SecondsSince(t0) > limit) {
      char buf[300];
      std::snprintf(buf, sizeof(buf),
                    "no camera answered on %s within %.1f s%s (start mrvs_camera serve --config ... on the camera "
                    "host; check the multicast route and the URL's ttl)",
                    bus_.url_text().c_str(), limit,
                    busy_.empty() ? "" : (" (" + std::to_string(busy_.size()) + " busy with other runs)").c_str());
      throw RunError(buf);
    }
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
  WaitForReady(left + s_.pipeline.peer_timeout_sec, "the camera " + camera_id_ +
                                                        " accepted the run but did not start it within " +
                                                        FormatDouble(s_.pipeline.peer_timeout_sec) + " s");
}

void LcmFrameSource::Expect(const mrvs::lcmt_mrvs_capture_request& request) {
  request_ = request;
  request_.run_id = run_id_;
  waiting_ = true;
  have_answer_ = have_unsound_ = false;
}

mrvs::lcmt_mrvs_feature LcmFrameSource::Capture(const mrvs::lcmt_mrvs_capture_request& request) {
  const auto t0 = Clock::now();
  Expect(request);
  bus_.Publish(ch_.capture, request_);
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
    if (waited > s_.pipeline.peer_timeout_sec) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "the camera did not answer frame %lld (t = %.3f s) within %.1f s",
                    static_cast<long long>(request.seq), request.t_sec, s_.pipeline.peer_timeout_sec);
      throw RunError(buf);
    }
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
  last_transport_us_ = std::max(0.0, total_us - answer_.render_time_us - answer_.extract_time_us);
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

// ------------------------------------------------------------------------------------------------------
// Camera side.

std::string CameraServeResult::Json() const {
  io::Json bad = io::Json::Object();
  for (const auto& [channel, n] : bad_messages_by_channel) bad.Set(channel, n);
  return io::Json::Object()
      .Set("ok", ok)
      .Set("error", error)
      .Set("run_id", run_id)
      .Set("frames_rendered", frames)
      .Set("requests", requests)
      .Set("repeated_requests", repeated_requests)
      .Set("unsound_requests", unsound_requests)
      .Set("bad_messages", bad_messages)
      .Set("bad_messages_by_channel", bad)
      .Set("foreign_messages", foreign_messages)
      .Dump(-1);
}

CameraServeResult ServeCamera(messaging::Bus& bus, CameraServer& server, const scenario::Scenario& s,
                              const std::string& run_id, const std::atomic<bool>* stop_requested,
                              double startup_allowance_sec) {
  const messaging::RunChannels ch = messaging::ChannelsFor(run_id);
  const int64_t bad0 = bus.bad_messages(), foreign0 = bus.foreign_messages();
  const auto bad_by_channel0 = bus.bad_messages_by_channel();
  CameraServeResult r;
  r.run_id = run_id;
  bool started = false, stop = false;
  bool have_request = false;
  mrvs::lcmt_mrvs_capture_request request;
  CaptureRequestGate gate(s, run_id);
  double t_last = 0.0;
  const int capture_token =
      bus.Subscribe<mrvs::lcmt_mrvs_capture_request>(ch.capture, [&](const mrvs::lcmt_mrvs_capture_request& m) {
        const auto verdict = gate.Classify(m);
        if (verdict == CaptureRequestGate::Verdict::kForeign) bus.NoteForeign();
        if (verdict != CaptureRequestGate::Verdict::kAccepted) return;
        request = m;
        have_request = true;
      });
  const int control_token = bus.Subscribe<Control>(ch.control, [&](const Control& m) {
    if (m.run_id != run_id) {
      bus.NoteForeign();
      return;
    }
    if (m.sender == "camera") return;
    if (m.kind == Control::STOP || m.kind == Control::ERROR) stop = true;
  });
  bus.CountForeignExcept(ch.prefix);
  int64_t control_seq = 0;
  auto send = [&](int8_t kind, const std::string& text) {
    bus.Publish(ch.control, ControlMessage(run_id, control_seq++, kind, "camera", t_last, text));
  };

  auto last_heard = Clock::now();
  auto last_ready = Clock::now() - std::chrono::seconds(1);
  auto finish = [&] {
    r.frames = server.frames_rendered();
    r.unsound_requests = gate.unsound();
    r.bad_messages = bus.bad_messages() - bad0;
    r.foreign_messages = bus.foreign_messages() - foreign0;
    for (const auto& [channel, n] : bus.bad_messages_by_channel()) {
      const auto it = bad_by_channel0.find(channel);
      const int64_t d = n - (it == bad_by_channel0.end() ? 0 : it->second);
      if (d > 0) r.bad_messages_by_channel[channel] = d;
    }
  };
  try {
    while (!stop) {
      if (stop_requested && stop_requested->load()) throw RunError(StopReason());
      if (!started && SecondsSince(last_ready) > kReadyIntervalSec) {
        send(Control::READY, "");
        last_ready = Clock::now();
      }
      bus.HandleFor(kPollMs);
      if (have_request) {
        have_request = false;
        started = true;
        last_heard = Clock::now();
        ++r.requests;
        if (request.seq == gate.last_seq()) ++r.repeated_requests;
        const mrvs::lcmt_mrvs_feature& answer = server.Answer(request);
        mrvs::lcmt_mrvs_feature out = answer;
        out.run_id = run_id;
        bus.Publish(ch.feature, out);
        gate.Answered(request.seq);
        t_last = request.t_sec;
        server.EncodeLast();  // after answering, while the controller simulates the frame
        continue;
      }
      const double silent = SecondsSince(last_heard);
      const double limit = started ? s.pipeline.peer_timeout_sec : s.pipeline.peer_timeout_sec + startup_allowance_sec;
      if (silent > limit) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), "the controller sent no capture request for %.1f s%s", silent,
                      started ? " (did mrvs_controller stop?)" : " after start-up (is mrvs_controller running?)");
        throw RunError(buf);
      }
    }
    server.Finish();
    r.ok = true;
    finish();
    send(Control::DONE, r.Json());
  } catch (const RunError& e) {
    r.error = e.what();
    try {
      server.Finish();
    } catch (const RunError& f) {
      r.error += std::string("; ") + f.what();
    }
    finish();
    try {
      send(Control::ERROR, r.error);
    } catch (const RunError&) {
    }
  }
  bus.Unsubscribe(capture_token);
  bus.Unsubscribe(control_token);
  return r;
}

void ReportCameraFailure(messaging::Bus& bus, const std::string& run_id, const std::string& why) {
  const messaging::RunChannels ch = messaging::ChannelsFor(run_id);
  for (int i = 0; i < 3; ++i) {  // repeated: UDP can drop it, and the controller may still be starting
    bus.Publish(ch.control, ControlMessage(run_id, i, Control::ERROR, "camera", 0.0, why));
    bus.HandleFor(static_cast<int>(1000 * kReadyIntervalSec));
  }
}

CameraServeResult ServeCameras(messaging::Bus& bus, const scenario::Scenario& s, const std::string& out_dir, bool once,
                               const std::atomic<bool>* stop_requested,
                               const std::function<void(const std::string&)>& log) {
  const scenario::CameraIdentity id = scenario::CameraIdentityOf(s);
  const std::string camera_id = HostName() + ":" + std::to_string(getpid());
  std::string serving;   // run id being served ("" when free)
  std::string accepted;  // a call accepted, waiting to be served
  std::string accepted_from;
  int64_t offer_seq = 0;
  auto offer = [&](const std::string& run_id, int8_t kind, const std::string& text) {
    Offer o;
    o.run_id = run_id;
    o.seq = offer_seq++;
    o.kind = kind;
    o.camera_id = camera_id;
    o.scenario = s.name;
    o.camera_hash = id.hash;
    if (kind == Offer::MISMATCH) o.keys = id.keys;
    o.num_keys = static_cast<int32_t>(o.keys.size());
    o.text = text;
    bus.Publish(messaging::kCameraOfferChannel, o);
  };
  bus.Subscribe<mrvs::lcmt_mrvs_camera_call>(messaging::kCameraCallChannel, [&](const mrvs::lcmt_mrvs_camera_call& c) {
    if (!messaging::IsValidRunId(c.run_id)) return;
    const std::string busy_with = !serving.empty() ? serving : accepted;
    if (!busy_with.empty() && busy_with != c.run_id) {
      offer(c.run_id, Offer::BUSY, "serving run " + busy_with);
    } else if (c.camera_hash != id.hash) {
      offer(c.run_id, Offer::MISMATCH, "camera hash " + id.hash);
    } else {
      if (busy_with.empty()) {
        accepted = c.run_id;
        accepted_from = c.scenario + " from " + c.host;
      }
      offer(c.run_id, Offer::ACCEPTED, "");
    }
  });
  log("serving scenario " + s.name + " (camera hash " + id.hash + ") on " + bus.url_text() + " as " + camera_id +
      "; waiting for controllers (mrvs_run --camera external)");
  CameraServeResult last;
  last.ok = true;
  while (true) {
    if (stop_requested && stop_requested->load()) {
      if (once) return last;
      CameraServeResult stopped;  // a server stopped between runs has done its job
      stopped.ok = true;
      return stopped;
    }
    bus.HandleFor(kPollMs * 5);
    if (accepted.empty()) continue;
    serving = accepted;
    accepted.clear();
    const std::string dir = out_dir + "/" + serving;
    try {  // this run's folder and files: a failure is this run's, told to its controller
      std::error_code ec;
      std::filesystem::create_directories(dir, ec);
      if (ec) throw RunError("cannot create the output folder " + dir + ": " + ec.message());
      log("run " + serving + " (" + accepted_from + "): writing " + dir + "/");
      CameraServer server(s, s.output.video ? dir + "/camera.mp4" : "");
      last = ServeCamera(bus, server, s, serving, stop_requested, /*startup_allowance_sec=*/2.0);
    } catch (const RunError& e) {  // this run's files cannot be made: the controller hears why
      ReportCameraFailure(bus, serving, e.what());
      last = CameraServeResult{};
      last.run_id = serving;
      last.error = e.what();
    }
    try {
      io::WriteJson(dir + "/camera_summary.json", io::ParseJson(last.Json()));
    } catch (const RunError& e) {
      log(std::string("run ") + serving + ": " + e.what());
    }
    log("run " + serving + ": " + (last.ok ? "done" : "failed: " + last.error) + ", " + std::to_string(last.frames) +
        " frames rendered");
    serving.clear();
    bus.CountForeignExcept("");
    if (once) return last;
  }
}

}  // namespace mrvs::pipeline
