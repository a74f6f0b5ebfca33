// Test tool: a hostile peer on a run's bus. For SECONDS it publishes, in turn, on the run's channels:
// random bytes, messages of the wrong type, truncated messages, messages whose first string length is
// 0 or INT32_MIN, well-formed messages naming another run (a STOP among them), capture requests of the
// run with unsound values (NaN pose, seq INT64_MAX, a wrong capture time), and traffic on another run's
// channels; and it answers each capture request of the run at once with unsound features (NaN centre,
// another capture time), racing the real camera. Prints what it sent as JSON.
//   usage: rogue_peer LCM_URL RUN_ID SECONDS MESSAGES_PER_SECOND
#include <lcm/lcm.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "mrvs/messaging/channels.h"
#include "mrvs/messaging/messages.h"

namespace {

lcm_t* g_lcm = nullptr;
std::map<std::string, long> g_sent;

void Raw(const std::string& channel, const std::vector<uint8_t>& bytes, const char* kind) {
  lcm_publish(g_lcm, channel.c_str(), bytes.data(), static_cast<unsigned>(bytes.size()));
  ++g_sent[kind];
}

template <class Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

// Every message type starts with its fingerprint (8 bytes) and then run_id: its length field is at 8.
std::vector<uint8_t> WithFirstStringLength(std::vector<uint8_t> buf, int32_t length) {
  const uint32_t u = static_cast<uint32_t>(length);
  for (int i = 0; i < 4; ++i) buf[8 + i] = static_cast<uint8_t>(u >> (24 - 8 * i));
  return buf;
}

struct Answerer {
  std::string run_id, feature_channel;
};

void OnCapture(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* a = static_cast<Answerer*>(user);
  mrvs::lcmt_mrvs_capture_request req;
  if (req.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0 || req.run_id != a->run_id) return;
  mrvs::lcmt_mrvs_feature f{};
  f.run_id = a->run_id;
  f.seq = req.seq;
  f.t_capture_sec = req.t_sec;
  f.status = mrvs::lcmt_mrvs_feature::STATUS_VALID;
  f.u_px = std::nan("");
  f.v_px = 240;
  f.area_px = 100;
  lcm_publish(g_lcm, a->feature_channel.c_str(), Encode(f).data(), static_cast<unsigned>(f.getEncodedSize()));
  ++g_sent["racing_nan_feature"];
  f.u_px = 320;
  f.t_capture_sec = req.t_sec + 1.0;
  lcm_publish(g_lcm, a->feature_channel.c_str(), Encode(f).data(), static_cast<unsigned>(f.getEncodedSize()));
  ++g_sent["racing_wrong_time_feature"];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: rogue_peer LCM_URL RUN_ID SECONDS MESSAGES_PER_SECOND\n");
    return 2;
  }
  g_lcm = lcm_create(argv[1]);
  if (!g_lcm) {
    std::fprintf(stderr, "rogue_peer: cannot start LCM on %s\n", argv[1]);
    return 1;
  }
  const std::string run_id = argv[2];
  const mrvs::messaging::RunChannels ch = mrvs::messaging::ChannelsFor(run_id);
  const mrvs::messaging::RunChannels other = mrvs::messaging::ChannelsFor("0ther0run");
  const double seconds = std::atof(argv[3]);
  const double rate = std::atof(argv[4]);
  Answerer answerer{run_id, ch.feature};
  lcm_subscribe(g_lcm, ch.capture.c_str(), &OnCapture, &answerer);

  std::mt19937 rng(12345);
  const std::string channels[] = {ch.capture, ch.feature, ch.control};
  mrvs::lcmt_mrvs_feature feature{};
  feature.run_id = run_id;
  feature.reason = "x";
  mrvs::lcmt_mrvs_run_control stop{};
  stop.run_id = run_id;
  stop.kind = mrvs::lcmt_mrvs_run_control::STOP;
  stop.sender = "controller";
  const auto t0 = std::chrono::steady_clock::now();
  long n = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    const std::string& c = channels[n % 3];
    switch ((n / 3) % 8) {
      case 0: {
        std::vector<uint8_t> junk(1 + rng() % 200);
        for (auto& b : junk) b = static_cast<uint8_t>(rng());
        Raw(c, junk, "random_bytes");
        break;
      }
      case 1:
        Raw(c, Encode(mrvs::lcmt_mrvs_arm_state{}), "wrong_type");
        break;
      case 2: {
        auto buf = c == ch.control ? Encode(stop) : Encode(feature);
        buf.resize(buf.size() / 2);
        Raw(c, buf, "truncated");
        break;
      }
      case 3:
        Raw(c, WithFirstStringLength(c == ch.control ? Encode(stop) : Encode(feature), 0), "string_length_0");
        break;
      case 4:
        Raw(c,
            WithFirstStringLength(c == ch.control ? Encode(stop) : Encode(feature),
                                  std::numeric_limits<int32_t>::min()),
            "string_length_int32_min");
        break;
      case 5: {  // well-formed, naming another run: a STOP, a capture request, a feature
        mrvs::lcmt_mrvs_run_control s = stop;
        s.run_id = "0ther0run";
        Raw(ch.control, Encode(s), "other_run_id");
        mrvs::lcmt_mrvs_capture_request r{};
        r.run_id = "0ther0run";
        r.depth_m = 1.0;
        Raw(ch.capture, Encode(r), "other_run_id");
        mrvs::lcmt_mrvs_feature f = feature;
        f.run_id = "0ther0run";
        Raw(ch.feature, Encode(f), "other_run_id");
        break;
      }
      case 6: {  // the run's own capture requests with unsound values
        mrvs::lcmt_mrvs_capture_request r{};
        r.run_id = run_id;
        r.depth_m = 1.0;
        r.seq = 1;
        r.t_sec = 0.04;
        r.p_WC_m[0] = std::nan("");
        Raw(ch.capture, Encode(r), "unsound_request");
        r.p_WC_m[0] = 0.3;
        r.seq = std::numeric_limits<int64_t>::max();
        Raw(ch.capture, Encode(r), "unsound_request");
        r.seq = 1;
        r.t_sec = 123.0;
        Raw(ch.capture, Encode(r), "unsound_request");
        break;
      }
      case 7:  // another run's channels
        Raw(other.feature, Encode(feature), "other_run_channel");
        Raw(other.capture, Encode(mrvs::lcmt_mrvs_capture_request{}), "other_run_channel");
        break;
    }
    ++n;
    lcm_handle_timeout(g_lcm, 0);  // answer pending capture requests
    const auto next = t0 + std::chrono::duration<double>(n / rate);
    while (std::chrono::steady_clock::now() < next) lcm_handle_timeout(g_lcm, 1);
  }
  std::printf("{");
  const char* sep = "";
  for (const auto& [kind, count] : g_sent) {
    std::printf("%s\"%s\": %ld", sep, kind.c_str(), count);
    sep = ", ";
  }
  std::printf("}\n");
  lcm_destroy(g_lcm);
  return 0;
}
