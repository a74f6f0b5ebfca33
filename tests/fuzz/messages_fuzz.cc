// Fuzz target: whatever arrives on a run's bus, handled as the receiving processes handle it. One memq
// bus holds the controller's side (pipeline::LcmFrameSource, waiting for a frame) and the camera's
// (pipeline::CaptureRequestGate on the capture channel, the camera server's call handling). The input is
// a sequence of messages: [channel selector][mode][...]; mode 0 publishes the next bytes as they are,
// mode 1 builds a well-formed message of the channel's type from the next bytes (so that the fuzzer
// reaches the value checks, not only the wire check). Nothing may crash, throw out of the bus, or let an
// unsound answer through.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/pipeline/lcm_link.h"
#include "mrvs/scenario/loader.h"

#ifndef MRVS_SOURCE_DIR
#error "MRVS_SOURCE_DIR must be defined by the build"
#endif

namespace {

using namespace mrvs;

class Bytes {
 public:
  Bytes(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  bool empty() const { return n_ == 0; }
  uint8_t U8() { return n_ ? (--n_, *d_++) : 0; }
  int64_t I64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8) | U8();
    return static_cast<int64_t>(v);
  }
  int64_t Small() { return static_cast<int64_t>(U8() % 8) - 1; }  // -1 .. 6: near the frames in play
  double Double() {
    switch (U8() % 8) {
      case 0:
        return std::nan("");
      case 1:
        return HUGE_VAL;
      case 2:
        return -1e308;
      case 3:
        return 0.0;
      default: {
        uint64_t v = static_cast<uint64_t>(I64());
        double d;
        std::memcpy(&d, &v, sizeof(d));
        return (U8() & 1) ? d : static_cast<double>(static_cast<int16_t>(v)) / 16.0;  // raw bits or a plain value
      }
    }
  }
  std::string String(const std::string& run_id) {
    switch (U8() % 4) {
      case 0:
        return run_id;
      case 1:
        return "0ther";
      case 2:
        return "";
      default: {
        std::string s;
        for (uint8_t n = U8() % 40; n > 0 && !empty(); --n) s.push_back(static_cast<char>(U8()));
        return s;
      }
    }
  }
  std::vector<uint8_t> Take(size_t n) {
    n = std::min(n, n_);
    std::vector<uint8_t> v(d_, d_ + n);
    d_ += n;
    n_ -= n;
    return v;
  }

 private:
  const uint8_t* d_;
  size_t n_;
};

struct Harness {
  scenario::Scenario s = scenario::LoadScenario(std::string(MRVS_SOURCE_DIR) + "/config/default.yaml");
  messaging::Bus bus{"memq://"};
  std::string run_id = "fuzz0run";
  messaging::RunChannels ch = messaging::ChannelsFor(run_id);
  pipeline::LcmFrameSource source{bus, s, run_id, nullptr};
  pipeline::CaptureRequestGate gate{s, run_id};
  int64_t calls = 0;
  Harness() {
    bus.Subscribe<lcmt_mrvs_capture_request>(ch.capture, [this](const lcmt_mrvs_capture_request& m) {
      if (gate.Classify(m) == pipeline::CaptureRequestGate::Verdict::kAccepted) gate.Answered(m.seq);
    });
    bus.Subscribe<lcmt_mrvs_camera_call>(messaging::kCameraCallChannel, [this](const lcmt_mrvs_camera_call& c) {
      if (messaging::IsValidRunId(c.run_id)) ++calls;
    });
    bus.Subscribe<lcmt_mrvs_camera_offer>(messaging::kCameraOfferChannel, [](const lcmt_mrvs_camera_offer& o) {
      (void)scenario::DescribeKeyDifferences(o.keys, o.keys);
    });
  }
};

template <class Msg>
void PublishChecked(messaging::Bus& bus, const std::string& channel, const Msg& m) {
  try {
    bus.Publish(channel, m);
  } catch (const RunError&) {  // a string with a NUL byte does not encode whole: refused, as designed
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Harness h;
  Bytes in(data, size);
  lcmt_mrvs_capture_request expected{};
  expected.seq = 3;
  expected.t_sec = 3 * h.s.timing.output_period_sec;
  expected.p_WC_m[0] = 0.3;
  expected.p_WC_m[1] = 0.4;
  expected.depth_m = h.s.camera.depth_m;
  h.source.Expect(expected);
  for (int n = 0; n < 32 && !in.empty(); ++n) {
    const uint8_t which = in.U8() % 6;
    const std::string channels[] = {h.ch.capture,
                                    h.ch.feature,
                                    h.ch.control,
                                    h.ch.arm_state,
                                    messaging::kCameraCallChannel,
                                    messaging::kCameraOfferChannel};
    const std::string& channel = channels[which];
    if (in.U8() % 2 == 0) {
      const std::vector<uint8_t> raw = in.Take(in.U8());
      h.bus.PublishRaw(channel, raw.data(), static_cast<int>(raw.size()));
    } else if (which == 0) {
      lcmt_mrvs_capture_request r{};
      r.run_id = in.String(h.run_id);
      r.seq = (in.U8() & 1) ? in.I64() : in.Small();
      r.attempt = static_cast<int32_t>(in.Small());
      r.t_sec = (in.U8() & 1) ? r.seq * h.s.timing.output_period_sec : in.Double();
      r.p_WC_m[0] = in.Double();
      r.p_WC_m[1] = in.Double();
      r.theta_rad = in.Double();
      r.depth_m = (in.U8() & 1) ? h.s.camera.depth_m : in.Double();
      PublishChecked(h.bus, channel, r);
    } else if (which == 1) {
      lcmt_mrvs_feature f{};
      f.run_id = in.String(h.run_id);
      f.seq = (in.U8() & 1) ? expected.seq : in.Small();
      f.t_capture_sec = (in.U8() & 1) ? expected.t_sec : in.Double();
      f.status = static_cast<int8_t>(in.U8() % 5) - 1;  // -1 .. 3: the three statuses and two unknown ones
      f.reason = in.String(h.run_id);
      f.u_px = in.Double();
      f.v_px = in.Double();
      f.area_px = in.Double();
      f.u_true_px = in.Double();
      f.v_true_px = in.Double();
      f.p_WO_true_m[0] = in.Double();
      f.p_WO_true_m[1] = in.Double();
      f.render_time_us = in.Double();
      f.extract_time_us = in.Double();
      f.encode_time_us = in.Double();
      PublishChecked(h.bus, channel, f);
    } else if (which == 2) {
      lcmt_mrvs_run_control c{};
      c.run_id = in.String(h.run_id);
      c.seq = in.I64();
      c.t_sec = in.Double();
      c.kind = static_cast<int8_t>(in.U8());
      c.sender = (in.U8() & 1) ? "camera" : in.String(h.run_id);
      c.text = in.String(h.run_id);
      PublishChecked(h.bus, channel, c);
    } else if (which == 4) {
      lcmt_mrvs_camera_call c{};
      c.run_id = in.String(h.run_id);
      c.camera_hash = in.String(h.run_id);
      PublishChecked(h.bus, channel, c);
    } else {
      lcmt_mrvs_camera_offer o{};
      o.run_id = in.String(h.run_id);
      o.kind = static_cast<int8_t>(in.U8());
      for (uint8_t k = in.U8() % 4; k > 0; --k) o.keys.push_back(in.String(h.run_id));
      o.num_keys = static_cast<int32_t>(o.keys.size());
      PublishChecked(h.bus, channel, o);
    }
    try {
      while (h.bus.HandleFor(0)) {
      }
    } catch (const RunError&) {  // a handler's RunError reaches the caller, never LCM's C code
    }
  }
  if (h.source.answered()) {  // what the controller took must have passed the checks
    const std::string why = pipeline::CheckFeatureAnswer(h.source.answer(), expected, h.s.camera);
    if (!why.empty() || h.source.answer().run_id != h.run_id) std::abort();
  }
  return 0;
}
