#include "mrvs/messaging/udpm_receiver.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fmt/core.h>

#include "mrvs/common/error.h"

namespace mrvs::messaging {

namespace {

constexpr uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr size_t kShortHeader = 8;
constexpr size_t kLongHeader = 20;

uint32_t U32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint16_t U16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

// The length of the NUL-terminated channel at p (at most n bytes there), or npos when there is no NUL
// within LCM's longest channel name.
size_t ChannelLength(const uint8_t* p, size_t n) {
  const size_t limit = std::min(n, DatagramAssembler::kMaxChannel + 1);
  const void* nul = std::memchr(p, 0, limit);
  return nul ? static_cast<size_t>(static_cast<const uint8_t*>(nul) - p) : std::string::npos;
}

// Offsets in what a UDP socket's filter sees: the UDP header (8 bytes), then LCM's datagram.
constexpr uint32_t kUdp = 8;
constexpr uint32_t kShortChannel = kUdp + kShortHeader;  // a short datagram's channel
constexpr uint32_t kLongChannel = kUdp + kLongHeader;    // a first fragment's channel
constexpr uint32_t kFragmentNumber = kUdp + 16;
constexpr uint32_t kKeep = 0xffffffff;  // return values: bytes to keep (all), or 0 (drop)

// A classic BPF program, built forward: conditional jumps (8-bit offsets) go a short way forward, to
// an instruction emitted later, patched once it is known.
class Program {
 public:
  size_t size() const { return code_.size(); }
  size_t Emit(uint16_t code, uint32_t k, uint8_t jt = 0, uint8_t jf = 0) {
    code_.push_back(sock_filter{code, jt, jf, k});
    return code_.size() - 1;
  }
  size_t Return(uint32_t k) { return Emit(BPF_RET | BPF_K, k); }
  // Jumps of instruction `at` to the next instruction emitted.
  void TrueHere(size_t at) { code_[at].jt = Offset(at); }
  void FalseHere(size_t at) { code_[at].jf = Offset(at); }
  void JumpHere(size_t at) { code_[at].k = static_cast<uint32_t>(code_.size() - at - 1); }  // BPF_JA

  // Compares the bytes at X + 0 .. with `bytes`; returns the jumps taken on a difference (each to be
  // patched with FalseHere), and falls through when all are equal.
  std::vector<size_t> Equal(const std::string& bytes) {
    std::vector<size_t> differ;
    size_t at = 0;
    while (at < bytes.size()) {
      const size_t left = bytes.size() - at;
      const size_t width = left >= 4 ? 4 : left >= 2 ? 2 : 1;
      uint32_t value = 0;
      for (size_t i = 0; i < width; ++i) value = (value << 8) | static_cast<uint8_t>(bytes[at + i]);
      const uint16_t size = width == 4 ? BPF_W : width == 2 ? BPF_H : BPF_B;
      Emit(BPF_LD | size | BPF_IND, static_cast<uint32_t>(at));
      differ.push_back(Emit(BPF_JMP | BPF_JEQ | BPF_K, value));
      at += width;
    }
    return differ;
  }
  void DifferHere(const std::vector<size_t>& jumps) {
    for (size_t j : jumps) FalseHere(j);
  }
  std::vector<sock_filter> Take() { return std::move(code_); }

 private:
  uint8_t Offset(size_t at) const {
    const size_t d = code_.size() - at - 1;
    MRVS_CHECK(d <= 255, "socket filter jump too long");
    return static_cast<uint8_t>(d);
  }
  std::vector<sock_filter> code_;
};

// The start of both filters: X = the offset of the datagram's channel; a fragment after the first is kept
// or dropped as `later_fragments` says; what is not LCM's is dropped. Falls through with X set.
void ChannelOffset(Program& p, uint32_t later_fragments) {
  p.Emit(BPF_LD | BPF_W | BPF_ABS, kUdp);  // the magic
  const size_t is_short = p.Emit(BPF_JMP | BPF_JEQ | BPF_K, kMagicShort);
  const size_t is_long = p.Emit(BPF_JMP | BPF_JEQ | BPF_K, kMagicLong);
  p.FalseHere(is_long);
  p.Return(0);
  p.TrueHere(is_long);
  p.Emit(BPF_LD | BPF_H | BPF_ABS, kFragmentNumber);
  const size_t first = p.Emit(BPF_JMP | BPF_JEQ | BPF_K, 0);
  p.FalseHere(first);
  p.Emit(BPF_LD | BPF_W | BPF_LEN, 0);
  const size_t whole_header = p.Emit(BPF_JMP | BPF_JGE | BPF_K, kUdp + kLongHeader);
  p.TrueHere(whole_header);
  p.Return(later_fragments);
  p.FalseHere(whole_header);
  p.Return(0);
  p.TrueHere(first);
  p.Emit(BPF_LDX | BPF_W | BPF_IMM, kLongChannel);
  const size_t to_channel = p.Emit(BPF_JMP | BPF_JA, 0);
  p.TrueHere(is_short);  // (its jf is 0: on to is_long)
  p.Emit(BPF_LDX | BPF_W | BPF_IMM, kShortChannel);
  p.JumpHere(to_channel);
}

}  // namespace

std::vector<sock_filter> ChannelFilter(const std::vector<std::string>& channels) {
  Program p;
  ChannelOffset(p, kKeep);
  for (const std::string& c : channels) {
    const std::vector<size_t> differ = p.Equal(std::string(c.c_str(), c.size() + 1));  // with its NUL
    p.Return(kKeep);
    p.DifferHere(differ);
  }
  p.Return(0);
  return p.Take();
}

std::vector<sock_filter> PrefixFilter(const std::string& prefix, const std::string& except_prefix,
                                      const std::vector<std::string>& except) {
  Program p;
  ChannelOffset(p, 0);
  const std::vector<size_t> other = p.Equal(prefix);
  const size_t matches = p.Emit(BPF_JMP | BPF_JA, 0);
  p.DifferHere(other);
  p.Return(0);
  p.JumpHere(matches);
  if (!except_prefix.empty()) {
    const std::vector<size_t> differ = p.Equal(except_prefix);
    p.Return(0);
    p.DifferHere(differ);
  }
  for (const std::string& c : except) {
    const std::vector<size_t> differ = p.Equal(std::string(c.c_str(), c.size() + 1));
    p.Return(0);
    p.DifferHere(differ);
  }
  p.Return(kKeep);
  return p.Take();
}

bool ParseUdpmUrl(const std::string& url, UdpmAddress* out) {
  std::string u = url;
  if (u.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    u = env && *env ? env : "udpm://239.255.76.67:7667";
  }
  if (u.rfind("udpm://", 0) != 0) return false;
  UdpmAddress a;
  const size_t q = u.find('?');
  const std::string host = u.substr(7, q == std::string::npos ? std::string::npos : q - 7);
  if (!host.empty()) {
    const size_t colon = host.find(':');
    a.group = host.substr(0, colon);
    if (colon != std::string::npos) a.port = std::atoi(host.c_str() + colon + 1);
  }
  if (q != std::string::npos) {
    // name=value&name=value: only recv_buf_size matters to the receiving side.
    size_t at = q + 1;
    while (at < u.size()) {
      const size_t amp = std::min(u.find('&', at), u.size());
      const std::string kv = u.substr(at, amp - at);
      const size_t eq = kv.find('=');
      if (eq != std::string::npos && kv.compare(0, eq, "recv_buf_size") == 0)
        a.recv_buf_size = static_cast<int>(std::strtol(kv.c_str() + eq + 1, nullptr, 0));
      at = amp + 1;
    }
  }
  *out = a;
  return true;
}

bool DatagramAssembler::Add(uint64_t sender, const uint8_t* p, size_t n, Message* out) {
  if (n < kShortHeader) {
    ++malformed_;
    return false;
  }
  const uint32_t magic = U32(p);
  if (magic == kMagicLong) return AddFragment(sender, p, n, out);
  if (magic != kMagicShort) {
    ++malformed_;
    return false;
  }
  const size_t len = ChannelLength(p + kShortHeader, n - kShortHeader);
  if (len == std::string::npos) {
    ++malformed_;
    return false;
  }
  const char* channel = reinterpret_cast<const char*>(p + kShortHeader);
  if (!wants_(channel)) return false;
  out->channel = channel;
  out->data = p + kShortHeader + len + 1;
  out->size = n - kShortHeader - len - 1;
  return true;
}

bool DatagramAssembler::AddFragment(uint64_t sender, const uint8_t* p, size_t n, Message* out) {
  if (n < kLongHeader) {
    ++malformed_;
    return false;
  }
  const uint32_t seqno = U32(p + 4);
  const uint32_t size = U32(p + 8);
  const uint32_t offset = U32(p + 12);
  const uint16_t number = U16(p + 16);
  const uint16_t count = U16(p + 18);
  const uint8_t* payload = p + kLongHeader;
  size_t payload_size = n - kLongHeader;
  if (count == 0 || number >= count || size > kMaxFragmentedMessage) {
    ++malformed_;
    return false;
  }
  auto it =
      std::find_if(unfinished_.begin(), unfinished_.end(), [&](const Unfinished& u) { return u.sender == sender; });
  // A sender sends one message at a time: a fragment of another one ends the message before it.
  if (it != unfinished_.end() && (it->seqno != seqno || it->data.size() != size || it->have.size() != count)) {
    Drop(static_cast<size_t>(it - unfinished_.begin()));
    it = unfinished_.end();
  }
  if (number == 0) {
    const size_t len = ChannelLength(payload, payload_size);
    if (len == std::string::npos) {
      ++malformed_;
      return false;
    }
    const char* channel = reinterpret_cast<const char*>(payload);
    if (it == unfinished_.end()) {
      if (!wants_(channel)) return false;
      while (!unfinished_.empty() &&
             (unfinished_.size() >= kMaxUnfinished || unfinished_bytes_ + size > kMaxUnfinishedBytes)) {
        auto oldest =
            std::min_element(unfinished_.begin(), unfinished_.end(),
                             [](const Unfinished& a, const Unfinished& b) { return a.last_use < b.last_use; });
        Drop(static_cast<size_t>(oldest - unfinished_.begin()));
      }
      Unfinished u;
      u.sender = sender;
      u.seqno = seqno;
      u.remaining = count;
      u.data.assign(size, 0);
      u.have.assign(count, false);
      unfinished_bytes_ += size;
      unfinished_.push_back(std::move(u));
      it = unfinished_.end() - 1;
    }
    it->channel.assign(channel, len);
    payload += len + 1;
    payload_size -= len + 1;
  } else if (it == unfinished_.end()) {
    return false;  // the message's first fragment was lost, or its channel is not wanted
  }
  if (offset > size || payload_size > size - offset) {
    ++malformed_;
    Drop(static_cast<size_t>(it - unfinished_.begin()));
    return false;
  }
  it->last_use = ++clock_;
  if (it->have[number]) return false;  // a repeat
  it->have[number] = true;
  std::memcpy(it->data.data() + offset, payload, payload_size);
  if (--it->remaining != 0) return false;
  channel_ = std::move(it->channel);
  done_ = std::move(it->data);
  unfinished_bytes_ -= done_.size();
  unfinished_.erase(it);
  out->channel = channel_.c_str();
  out->data = done_.data();
  out->size = done_.size();
  return true;
}

void DatagramAssembler::Drop(size_t i) {
  unfinished_bytes_ -= unfinished_[i].data.size();
  unfinished_.erase(unfinished_.begin() + static_cast<std::ptrdiff_t>(i));
  ++dropped_unfinished_;
}

UdpmSocket::UdpmSocket(const UdpmAddress& address) : name_(fmt::format("{}:{}", address.group, address.port)) {
  sockaddr_in bind_to{};
  bind_to.sin_family = AF_INET;
  bind_to.sin_addr.s_addr = htonl(INADDR_ANY);
  bind_to.sin_port = htons(static_cast<uint16_t>(address.port));
  ip_mreq join{};
  if (address.port <= 0 || address.port > 65535 || inet_pton(AF_INET, address.group.c_str(), &join.imr_multiaddr) != 1)
    throw RunError("cannot receive LCM messages on " + name_ + ": not a multicast group and port");
  join.imr_interface.s_addr = htonl(INADDR_ANY);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw RunError(fmt::format("cannot receive LCM messages on {}: {}: {}", name_, what, why));
  };
  if (fd_ < 0) fail("socket");
  const int one = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) fail("SO_REUSEADDR");
  sock_filter nothing = BPF_STMT(BPF_RET | BPF_K, 0);
  const sock_fprog keep_nothing{1, &nothing};
  if (::setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &keep_nothing, sizeof keep_nothing) != 0) fail("a socket filter");
  if (address.recv_buf_size > 0)  // as liblcm: a smaller buffer than asked for is the kernel's limit, not an error
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &address.recv_buf_size, sizeof address.recv_buf_size);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&bind_to), sizeof bind_to) != 0) fail("bind");
  if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &join, sizeof join) != 0) fail("joining the group");
}

void UdpmSocket::SetFilter(const std::vector<sock_filter>& program) {
  MRVS_CHECK(!program.empty() && program.size() <= BPF_MAXINSNS, "socket filter size");
  const sock_fprog p{static_cast<unsigned short>(program.size()), const_cast<sock_filter*>(program.data())};
  if (::setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &p, sizeof p) != 0)
    throw RunError(fmt::format("cannot filter LCM's socket on {}: {}", name_, std::strerror(errno)));
}

int64_t UdpmSocket::DiscardQueued() {
  int64_t n = 0;
  char head[8];
  while (::recv(fd_, head, sizeof head, MSG_DONTWAIT | MSG_TRUNC) >= 0) ++n;
  return n;
}

UdpmSocket::~UdpmSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpmSocket::Got UdpmSocket::Receive(int timeout_ms, uint8_t* buffer, size_t* n, uint64_t* sender) {
  for (bool waited = false;; waited = true) {
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t r =
        ::recvfrom(fd_, buffer, kMaxDatagram, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_len);
    if (r >= 0) {
      *n = static_cast<size_t>(r);
      *sender = (uint64_t{ntohl(from.sin_addr.s_addr)} << 16) | ntohs(from.sin_port);
      return Got::kDatagram;
    }
    if (errno == EINTR) return Got::kInterrupted;
    if (errno != EAGAIN && errno != EWOULDBLOCK)
      throw RunError(fmt::format("LCM's socket on {} failed: {}", name_, std::strerror(errno)));
    if (waited || timeout_ms <= 0) return Got::kTimeout;
    pollfd p{fd_, POLLIN, 0};
    const int k = ::poll(&p, 1, timeout_ms);
    if (k < 0 && errno == EINTR) return Got::kInterrupted;
    if (k < 0) throw RunError(fmt::format("waiting on LCM's socket on {} failed: {}", name_, std::strerror(errno)));
    if (k == 0) return Got::kTimeout;
  }
}

}  // namespace mrvs::messaging
