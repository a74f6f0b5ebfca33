#pragma once
// The receiving side of LCM's UDP multicast transport (udpm://), read by the thread that handles the
// messages. liblcm 1.3.1 receives on a thread of its own and hands each datagram to the handling thread
// through a pipe, so that a message wakes its receiver twice and a request and its answer wake the two
// processes four times; here the handling thread waits on the multicast socket itself. Publishing stays
// with liblcm, and what is sent and received is LCM's own wire format, so lcm-spy, lcm-logger and any
// other LCM process on the URL see and send the same messages as before.
//
// LCM's datagrams (lcm_udpm.c, protocol "LC02"/"LC03", all integers big-endian):
//   short:    u32 magic 0x4c433032, u32 seqno, channel NUL-terminated, payload
//   fragment: u32 magic 0x4c433033, u32 seqno, u32 message size, u32 offset of this fragment's payload,
//             u16 fragment number, u16 fragments in the message; fragment 0 starts its payload with the
//             NUL-terminated channel, and offsets count the message's bytes only.
// A message of more than 65 499 bytes (channel included) is sent in fragments.
//
// Every process on the URL receives every datagram of the group. So that other runs' traffic neither
// wakes the handling thread nor fills its socket's queue while it renders or waits (liblcm's thread
// drains the queue all the time, and drops what no subscription wants), the kernel filters each datagram
// before it is queued: a socket filter (classic BPF) that keeps only the subscribed channels.
#include <linux/filter.h>
#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mrvs::messaging {

/// What a udpm:// URL names ("" = LCM's default URL: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667).
struct UdpmAddress {
  std::string group = "239.255.76.67";
  int port = 7667;
  int recv_buf_size = 0;  // SO_RCVBUF asked for by the URL's recv_buf_size; 0 = the kernel's default
};

/// False when `url` (after the default) is not udpm://; then *out is left as it was.
bool ParseUdpmUrl(const std::string& url, UdpmAddress* out);

/// Turns LCM's datagrams into messages: short ones at once, fragments once every fragment of a message
/// from one sender has come. Anything that is not a well-formed LCM datagram is counted and dropped,
/// as liblcm drops it; so are the fragments of messages that no one wants (liblcm's "no subscriber").
class DatagramAssembler {
 public:
  /// LCM's limits: a channel name of at most 63 bytes; here a message of at most 4 MiB (this project's
  /// messages are a few KiB at most; liblcm takes 256 MiB) and, as liblcm, at most 16 MiB of unfinished
  /// ones: a 20-byte datagram can claim a message's size, and the room is taken as it comes.
  static constexpr size_t kMaxChannel = 63;
  static constexpr size_t kMaxFragmentedMessage = size_t{1} << 22;
  static constexpr size_t kMaxUnfinishedBytes = size_t{1} << 24;
  static constexpr size_t kMaxUnfinished = 64;

  struct Message {
    const char* channel = nullptr;
    const uint8_t* data = nullptr;
    size_t size = 0;
  };

  /// `wants(channel)`: whether a message on that channel would be handled.
  explicit DatagramAssembler(std::function<bool(const char*)> wants) : wants_(std::move(wants)) {}

  /// One datagram of `n` bytes from `sender` (an address and port, as a key). True when it makes a
  /// message that is wanted; *out then points into this object or into `p` until the next call.
  bool Add(uint64_t sender, const uint8_t* p, size_t n, Message* out);

  /// Datagrams that were not LCM's (too short, another magic, no NUL within a channel's length,
  /// a fragment that contradicts its message).
  int64_t malformed() const { return malformed_; }
  /// Messages begun in fragments and dropped unfinished (a newer message from the same sender, or room
  /// for others).
  int64_t dropped_unfinished() const { return dropped_unfinished_; }
  size_t unfinished() const { return unfinished_.size(); }

 private:
  struct Unfinished {
    uint64_t sender = 0;
    uint32_t seqno = 0;
    uint64_t last_use = 0;
    uint32_t remaining = 0;
    std::string channel;
    std::vector<uint8_t> data;
    std::vector<bool> have;  // per fragment number
  };
  bool AddFragment(uint64_t sender, const uint8_t* p, size_t n, Message* out);
  void Drop(size_t i);

  std::function<bool(const char*)> wants_;
  std::vector<Unfinished> unfinished_;
  size_t unfinished_bytes_ = 0;
  uint64_t clock_ = 0;
  std::string channel_;        // the last message's channel (fragmented ones)
  std::vector<uint8_t> done_;  // the last message's bytes (fragmented ones)
  int64_t malformed_ = 0;
  int64_t dropped_unfinished_ = 0;
};

/// Socket filters (classic BPF, offsets from the UDP header, as the kernel runs them on a UDP socket).
/// They look at the channel of LCM's short datagrams and of the first fragment of a message.
/// Keeps the datagrams on exactly these channels, and every fragment after a message's first (they name
/// no channel; DatagramAssembler keeps only those of a message it began).
std::vector<sock_filter> ChannelFilter(const std::vector<std::string>& channels);
/// Keeps the datagrams whose channel starts with `prefix`, except those that start with `except_prefix`
/// (unless it is "") and those on one of the `except` channels; no fragment after a message's first, nor
/// a datagram too short to hold `except_prefix` where its channel starts (no message is so short).
std::vector<sock_filter> PrefixFilter(const std::string& prefix, const std::string& except_prefix,
                                      const std::vector<std::string>& except);

/// A socket bound to the URL's port and joined to its group, as liblcm's own receive socket is
/// (SO_REUSEADDR, so that every LCM process on the host receives every datagram), behind a socket
/// filter: at first one that keeps nothing, set before the socket is bound.
class UdpmSocket {
 public:
  /// RunError naming the URL's group and port when the socket cannot be made, bound or joined.
  explicit UdpmSocket(const UdpmAddress& address);
  /// Replaces the socket filter (datagrams queued already stay). RunError if the kernel refuses it.
  void SetFilter(const std::vector<sock_filter>& program);
  ~UdpmSocket();
  UdpmSocket(const UdpmSocket&) = delete;
  UdpmSocket& operator=(const UdpmSocket&) = delete;

  enum class Got { kDatagram, kTimeout, kInterrupted };
  /// The largest datagram (UDP over IPv4 carries at most 65 507 bytes).
  static constexpr size_t kMaxDatagram = 65536;
  /// Waits up to timeout_ms (0: only what is there already) for one datagram, read into `buffer` of
  /// kMaxDatagram bytes: *n its length, *sender its address and port as a key. RunError on a socket error.
  Got Receive(int timeout_ms, uint8_t* buffer, size_t* n, uint64_t* sender);

  /// Reads and drops every datagram queued now; returns how many.
  int64_t DiscardQueued();

  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string name_;  // "239.255.76.67:7667", for errors
};

}  // namespace mrvs::messaging
