#pragma once
// A thin owner of one LCM instance for the pipeline's processes: typed publish, typed subscriptions that
// decode by hand so that random bytes or a message of the wrong type on a channel are counted and ignored
// (never a crash, never LCM's own stderr noise), and a bounded wait for messages.
//
// LCM 1.3.1 queues at most `queue_capacity` undelivered messages per subscription and silently drops the
// rest; the lockstep protocol keeps at most one message in flight per channel, so the default is ample.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm.h>

namespace mrvs::messaging {

// Channel names of the pipeline (DESIGN.md, data flow of one frame).
inline constexpr const char* kCaptureChannel = "MRVS_CAPTURE";    // lcmt_mrvs_capture_request
inline constexpr const char* kFeatureChannel = "MRVS_FEATURE";    // lcmt_mrvs_feature
inline constexpr const char* kArmStateChannel = "MRVS_ARM_STATE"; // lcmt_mrvs_arm_state
inline constexpr const char* kControlChannel = "MRVS_CONTROL";    // lcmt_mrvs_run_control

class Bus {
 public:
  /// Opens LCM on `url` ("" = LCM's default, $LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0).
  /// RunError if LCM cannot start (e.g. no multicast route).
  explicit Bus(const std::string& url, int queue_capacity = 64);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  template <class Msg>
  void Publish(const std::string& channel, const Msg& msg) {
    const int n = msg.getEncodedSize();
    buffer_.resize(static_cast<size_t>(n));
    msg.encode(buffer_.data(), 0, n);
    PublishRaw(channel, buffer_.data(), n);
  }
  void PublishRaw(const std::string& channel, const void* data, int size);

  /// Calls `fn` with each message on `channel` that decodes as Msg; others are counted as bad.
  template <class Msg>
  void Subscribe(const std::string& channel, std::function<void(const Msg&)> fn) {
    SubscribeRaw(channel, [this, fn = std::move(fn), channel](const void* data, int size) {
      Msg m;
      if (m.decode(data, 0, size) != size) {
        NoteBad(channel, size);
        return;
      }
      fn(m);
    });
  }

  /// Waits up to timeout_ms for one message and dispatches it. Returns false on timeout.
  /// RunError if LCM reports a failure.
  bool HandleFor(int timeout_ms);

  /// Messages on subscribed channels that did not decode (random bytes, wrong type, truncated).
  int64_t bad_messages() const { return bad_messages_; }
  const std::string& last_bad_message() const { return last_bad_; }
  const std::string& url() const { return url_; }

 private:
  struct RawSub;
  void SubscribeRaw(const std::string& channel, std::function<void(const void*, int)> fn);
  void NoteBad(const std::string& channel, int size);

  std::string url_;
  int queue_capacity_;
  lcm_t* lcm_ = nullptr;  // LCM's C API: subscriptions call plain functions with our own context
  std::vector<std::unique_ptr<RawSub>> subs_;
  std::vector<uint8_t> buffer_;
  int64_t bad_messages_ = 0;
  std::string last_bad_;
};

}  // namespace mrvs::messaging
