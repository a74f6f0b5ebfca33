#pragma once
// A thin owner of one LCM instance for the pipeline's processes: typed publish (checked encode), typed
// subscriptions that check each message's encoding before decoding it (wire_check.hpp) so that random
// bytes, a truncated message, hostile lengths or a message of the wrong type are counted per channel and
// ignored (never a crash, never LCM's own stderr noise), and a bounded wait for messages. Nothing a
// subscriber throws reaches LCM's C code: it is kept and rethrown by HandleFor.
//
// On a udpm:// URL the messages are received by the thread that calls HandleFor, from a multicast socket
// of the Bus's own (udpm_receiver.h), not by liblcm's receive thread: half the wake-ups per message.
// MRVS_LCM_RECEIVE=liblcm in the environment (or Receive::kLiblcm) keeps liblcm's receiving, to compare.
// liblcm (memq://, and udpm:// with kLiblcm) queues at most `queue_capacity` undelivered messages per
// subscription and silently drops the rest; the own socket queues in the kernel's receive buffer (the
// URL's recv_buf_size). The lockstep protocol keeps at most one message in flight per channel, so either
// is ample. Each run has channels of its own (channels.h), so other runs' traffic never reaches them.
#include <lcm/lcm.h>

#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <mrvs/wire_check.hpp>

#include "mrvs/common/error.h"
#include "mrvs/messaging/udpm_receiver.h"

namespace mrvs::messaging {

class Bus {
 public:
  /// Who receives a udpm:// URL's messages: the Bus's own socket, read by HandleFor's thread, or
  /// liblcm's receive thread. kFromEnvironment: MRVS_LCM_RECEIVE ("liblcm" or "socket"; unset: socket).
  enum class Receive { kFromEnvironment, kOwnSocket, kLiblcm };

  /// Opens LCM on `url` ("" = LCM's default, $LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0).
  /// RunError if LCM cannot start (apps check the URL with CheckUrl first); UserError for an
  /// MRVS_LCM_RECEIVE that is neither.
  explicit Bus(const std::string& url, int queue_capacity = 64, Receive receive = Receive::kFromEnvironment);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  /// RunError if the message cannot be encoded whole (e.g. a string holding a NUL byte) or not sent.
  template <class Msg>
  void Publish(const std::string& channel, const Msg& msg) {
    const int n = msg.getEncodedSize();
    buffer_.resize(static_cast<size_t>(n));
    if (msg.encode(buffer_.data(), 0, n) != n)
      throw RunError("cannot encode a " + std::string(Msg::getTypeName()) + " message for " + channel +
                     " (a text field holds a NUL byte?)");
    PublishRaw(channel, buffer_.data(), n);
  }
  void PublishRaw(const std::string& channel, const void* data, int size);

  /// Calls `fn` with each message on `channel` (an exact channel name) that passes the wire check and
  /// decodes as Msg; others are counted as bad. Returns a token for Unsubscribe.
  template <class Msg>
  int Subscribe(const std::string& channel, std::function<void(const Msg&)> fn) {
    return SubscribeRaw(channel, [this, fn = std::move(fn)](const char* ch, const void* data, int size) {
      Msg m;
      bool ok = wire::Check(static_cast<const Msg*>(nullptr), data, size);
      if (ok) {
        try {
          ok = m.decode(data, 0, size) == size;
        } catch (const std::exception&) {
          ok = false;
        }
      }
      if (!ok) {
        NoteBad(ch, size);
        return;
      }
      fn(m);
    });
  }
  void Unsubscribe(int token);

  /// Counts, as foreign, every message on a channel of this project ("MRVS_...") that belongs to no
  /// channel of `own_prefix` and is not a discovery channel: other runs' traffic on the same URL. Call
  /// again with another prefix when the process starts serving another run; "" stops counting.
  void CountForeignExcept(const std::string& own_prefix);
  /// A message on one of this run's channels that names another run (counted with the above).
  void NoteForeign() { ++foreign_messages_; }

  /// Waits up to timeout_ms for one message and dispatches it. Returns false on timeout.
  /// RunError if LCM reports a failure; rethrows what a subscriber threw.
  bool HandleFor(int timeout_ms);

  /// Messages on subscribed channels that did not pass the check or decode (random bytes, wrong type,
  /// truncated, hostile lengths), in all and per channel.
  int64_t bad_messages() const { return bad_messages_; }
  const std::map<std::string, int64_t>& bad_messages_by_channel() const { return bad_by_channel_; }
  const std::string& last_bad_message() const { return last_bad_; }
  /// Messages of other runs seen (see CountForeignExcept, NoteForeign). With the own socket, those
  /// queued on its socket for them are counted first.
  int64_t foreign_messages();
  /// Whether the Bus reads a udpm:// URL's socket itself (false: liblcm receives).
  bool receives_itself() const { return socket_ != nullptr; }
  /// Datagrams on the URL that were not LCM's, with the own socket (liblcm drops them unseen).
  int64_t malformed_datagrams() const { return assembler_ ? assembler_->malformed() : 0; }
  const std::string& url() const { return url_; }
  /// The URL as a person reads it ("the default LCM URL" when empty).
  std::string url_text() const;

 private:
  struct RawSub;
  int SubscribeRaw(const std::string& channel, std::function<void(const char*, const void*, int)> fn,
                   bool prefix = false);
  void NoteBad(const std::string& channel, int size);
  bool Wants(const char* channel) const;
  bool HandleOwnSocket(int timeout_ms);
  void FilterForSubscriptions();  // the own socket's filter: the subscribed channels
  void CountQueuedForeign();

  std::string url_;
  int queue_capacity_;
  lcm_t* lcm_ = nullptr;  // LCM's C API: subscriptions call plain functions with our own context
  std::map<int, std::unique_ptr<RawSub>> subs_;
  int next_token_ = 1;
  int foreign_token_ = 0;
  std::string own_prefix_;
  std::vector<uint8_t> buffer_;
  int64_t bad_messages_ = 0;
  std::map<std::string, int64_t> bad_by_channel_;
  std::string last_bad_;
  int64_t foreign_messages_ = 0;
  std::exception_ptr pending_;  // thrown by a subscriber inside LCM's dispatch; rethrown by HandleFor
  UdpmAddress address_;
  std::unique_ptr<UdpmSocket> socket_;          // udpm:// received here; null: liblcm receives
  std::unique_ptr<UdpmSocket> foreign_socket_;  // with socket_: other runs' messages, only counted
  std::unique_ptr<DatagramAssembler> assembler_;
  std::vector<uint8_t> datagram_;
  std::vector<int> matching_;  // tokens of the subscriptions a message goes to
};

/// RunError, in one line, when the multicast group of `url` ("" = LCM's default URL) has no route from
/// this host: LCM would print a block of its own and fail. Other URLs pass.
void CheckMulticastRoute(const std::string& url);

/// UserError unless `url` is empty (LCM's default) or a udpm:// URL: the pipeline's processes are
/// separate, so memq:// (one process) cannot carry a run, and other providers are not supported. Also
/// for an MRVS_LCM_RECEIVE that is neither socket nor liblcm.
void CheckUrl(const std::string& url);

}  // namespace mrvs::messaging
