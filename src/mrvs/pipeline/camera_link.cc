#include "mrvs/pipeline/camera_link.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/io/json.h"
#include "mrvs/pipeline/lcm_link_detail.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/pipeline/signals.h"
#include "mrvs/summary/run_folder.h"

namespace mrvs::pipeline {

namespace {

using namespace link_detail;  // NOLINT(build/namespaces): the two sides' shared helpers

}  // namespace

double ProcessCpuSec() {
  struct rusage u {};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

CameraServeResult ServeCamera(messaging::Bus& bus, CameraServer& server, const scenario::Scenario& s,
                              const std::string& run_id, const std::atomic<bool>* stop_requested,
                              double startup_allowance_sec, double cpu_sec_before) {
  const messaging::RunChannels ch = messaging::ChannelsFor(run_id);
  const int64_t bad0 = bus.bad_messages(), foreign0 = bus.foreign_messages();
  const auto bad_by_channel0 = bus.bad_messages_by_channel();
  CameraServeResult r;
  r.run_id = run_id;
  r.scheduling = EnterCriticalPathScheduling();  // the thread each frame waits for
  bool started = false, stop = false, controller_waits = false;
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
    if (m.kind == Control::READY) controller_waits = true;  // it came after our READY: answer at once
  });
  bus.CountForeignExcept(ch.prefix);
  int64_t control_seq = 0;
  auto send = [&](int8_t kind, const std::string& text) {
    bus.Publish(ch.control, ControlMessage(run_id, control_seq++, kind, "camera", t_last, text));
  };

  auto last_heard = Clock::now();
  auto last_ready = Clock::now() - std::chrono::seconds(1);
  auto finish = [&] {
    r.cpu_sec = ProcessCpuSec() - cpu_sec_before;
    struct rusage u {};
    ::getrusage(RUSAGE_SELF, &u);
    r.peak_rss_mb = static_cast<double>(u.ru_maxrss) / 1024.0;
    r.frames_rendered = server.frames_rendered();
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
      if (!started && (controller_waits || SecondsSince(last_ready) > kReadyIntervalSec)) {
        send(Control::READY, "");
        last_ready = Clock::now();
        controller_waits = false;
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
      if (silent > limit)
        throw RunError(
            fmt::format("the controller sent no capture request for {:.1f} s{}", silent,
                        started ? " (did mrvs_controller stop?)" : " after start-up (is mrvs_controller running?)"));
    }
    server.Finish();
    r.ok = true;
    finish();
    send(Control::DONE, io::DumpJson(r.ToJson()));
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
  const std::string camera_id = fmt::format("{}:{}", HostName(), getpid());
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
      const double cpu0 = ProcessCpuSec();
      CameraServer server(s, s.output.video ? summary::InRun(dir, summary::RunFile::kCameraVideo) : "");
      last = ServeCamera(bus, server, s, serving, stop_requested, /*startup_allowance_sec=*/2.0, cpu0);
    } catch (const RunError& e) {  // this run's files cannot be made: the controller hears why
      ReportCameraFailure(bus, serving, e.what());
      last = CameraServeResult{};
      last.run_id = serving;
      last.error = e.what();
    }
    try {
      io::WriteJson(summary::InRun(dir, summary::RunFile::kCameraSummary), last.ToJson());
    } catch (const RunError& e) {
      log(std::string("run ") + serving + ": " + e.what());
    }
    log(fmt::format("run {}: {}, {} frames rendered", serving, last.ok ? "done" : "failed: " + last.error,
                    last.frames_rendered));
    serving.clear();
    bus.CountForeignExcept("");
    if (once) return last;
  }
}

}  // namespace mrvs::pipeline
