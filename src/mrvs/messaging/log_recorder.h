#pragma once
// Records a run's LCM messages into an LCM log file (the event log that lcm-logger writes and
// lcm-logplayer reads: liblcm's lcm_eventlog), received by the project's own multicast socket
// (udpm_receiver.h) on a thread of its own, and accounts for every message it did not record.
//
// Nothing is lost quietly:
//  - the socket's receive buffer is made large (kReceiveBufferBytes, past the kernel's rmem_max where the
//    process may: SO_RCVBUFFORCE), so that a recording thread that waits for a core on a busy machine
//    finds the datagrams queued, not dropped (liblcm, and so lcm-logger, queues at most a few dozen
//    messages per subscription and drops the rest silently);
//  - each datagram is stamped by the kernel as it arrives (SO_TIMESTAMPNS), so that a late thread writes
//    the time the message was received, as the log format means it, not the time it was read;
//  - LCM numbers every message that one LCM instance publishes (the datagram's seqno, one more per message
//    on whatever channel), so the messages of each sender that never reached the socket are counted from
//    the gaps in its numbers (`missing`), and those the kernel dropped for want of room from the socket's
//    drop counter (`kernel_drops`, SO_MEMINFO): a message lost before a sender's first recorded one or
//    after its last shows only in the latter.
// The socket keeps every datagram of the URL (no socket filter, so that the drop counter counts only
// what did not fit); messages on channels without the prefix count for the senders' numbering and are
// not written.
#include <lcm/eventlog.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "mrvs/messaging/udpm_receiver.h"

namespace mrvs::messaging {

/// What a recording took and what it lost.
struct LogCounts {
  int64_t messages = 0;                       // written to the log
  std::map<std::string, int64_t> by_channel;  // written, per channel
  int64_t missing = 0;                        // messages of the recorded senders that never arrived
  int64_t kernel_drops = 0;                   // datagrams the socket had no room for (any channel)
  int64_t receive_buffer_bytes = 0;           // the socket's buffer, as the kernel set it
  int64_t malformed = 0;                      // datagrams that were not LCM's
  std::string error;                          // why the recording stopped early ("" if it did not)
  /// Whether the log holds every message: none missing, none dropped, no failure.
  bool complete() const { return missing == 0 && kernel_drops == 0 && error.empty(); }
};

class LogRecorder {
 public:
  /// 64 MiB: a run's messages are a few hundred bytes each and the kernel charges about 1-2 KiB of buffer
  /// per queued datagram, so tens of thousands of messages wait while the thread cannot run.
  static constexpr int kReceiveBufferBytes = 64 << 20;

  /// Opens `path` for writing (RunError naming it when it cannot be) and the socket on `url` ("" = LCM's
  /// default; UserError unless udpm://); when the constructor returns the socket is bound and joined, so
  /// nothing published after it is missed unless the kernel drops it. Records the messages whose channel
  /// starts with `channel_prefix`.
  LogRecorder(const std::string& url, const std::string& channel_prefix, const std::string& path);
  ~LogRecorder();
  LogRecorder(const LogRecorder&) = delete;
  LogRecorder& operator=(const LogRecorder&) = delete;

  /// Ends the recording once the socket has been idle for `idle_sec` (what the senders published before
  /// their end has reached the socket by then, on this host), at most `max_wait_sec` from now; writes the
  /// log's last events, closes it and returns the counts. Once only.
  LogCounts Finish(double idle_sec = 0.05, double max_wait_sec = 2.0);

  /// The counts so far (thread-safe).
  LogCounts counts() const;

 private:
  struct Sender {
    uint32_t next = 0;  // the seqno expected next
    int64_t missing = 0;
  };
  void Loop();
  void Take(uint64_t sender, const uint8_t* datagram, size_t n, int64_t utime);
  int64_t SocketDrops() const;

  std::string prefix_, path_;
  lcm_eventlog_t* log_ = nullptr;
  std::unique_ptr<UdpmSocket> socket_;
  DatagramAssembler assembler_;
  std::map<uint64_t, Sender> senders_;
  int64_t drops_at_start_ = 0;
  mutable std::mutex mutex_;  // guards counts_
  LogCounts counts_;
  std::atomic<bool> finishing_{false};
  std::atomic<double> idle_sec_{0.05};
  std::atomic<int64_t> deadline_ns_{0};
  std::thread thread_;
  bool finished_ = false;
};

/// The seqno of an LCM datagram (short or fragment; both carry it at bytes 4-7, big-endian); false when
/// `n` is too short to hold one.
bool DatagramSeqno(const uint8_t* p, size_t n, uint32_t* seqno);

}  // namespace mrvs::messaging
