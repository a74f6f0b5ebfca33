#include "mrvs/messaging/bus.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <fmt/core.h>

#include "mrvs/messaging/channels.h"

namespace mrvs::messaging {

struct Bus::RawSub {
  Bus* bus = nullptr;
  std::string channel;
  bool prefix = false;  // every channel that starts with `channel` (else that channel alone)
  std::function<void(const char*, const void*, int)> fn;
  lcm_subscription_t* handle = nullptr;  // liblcm's, when liblcm receives
  bool Matches(const char* ch) const {
    return prefix ? std::strncmp(ch, channel.c_str(), channel.size()) == 0 : channel == ch;
  }
  void Deliver(const char* ch, const void* data, int size) {
    if (bus->pending_) return;  // the first failure wins; HandleFor rethrows it
    try {
      fn(ch, data, size);
    } catch (...) {  // never into LCM's C code, never out of the dispatch
      bus->pending_ = std::current_exception();
    }
  }
  static void Handle(const lcm_recv_buf_t* rbuf, const char* ch, void* user) {
    static_cast<RawSub*>(user)->Deliver(ch, rbuf->data, static_cast<int>(rbuf->data_size));
  }
};

namespace {

bool OwnSocketWanted(Bus::Receive receive) {
  if (receive != Bus::Receive::kFromEnvironment) return receive == Bus::Receive::kOwnSocket;
  const char* env = std::getenv("MRVS_LCM_RECEIVE");
  const std::string v = env ? env : "";
  if (v.empty() || v == "socket") return true;
  if (v == "liblcm") return false;
  throw UserError("MRVS_LCM_RECEIVE=" + v + ": use socket (the default) or liblcm");
}

}  // namespace

Bus::Bus(const std::string& url, int queue_capacity, Receive receive) : url_(url), queue_capacity_(queue_capacity) {
  const bool own = OwnSocketWanted(receive);
  CheckMulticastRoute(url);
  lcm_ = lcm_create(url.empty() ? nullptr : url.c_str());
  if (!lcm_)
    throw RunError("cannot start LCM on " + url_text() +
                   " (for UDP multicast the interface needs a route: ip route add 224.0.0.0/4 dev lo)");
  if (own && ParseUdpmUrl(url, &address_)) {
    try {
      socket_ = std::make_unique<UdpmSocket>(address_);
      FilterForSubscriptions();
    } catch (...) {
      lcm_destroy(lcm_);
      throw;
    }
    assembler_ = std::make_unique<DatagramAssembler>([this](const char* ch) { return Wants(ch); });
    datagram_.resize(UdpmSocket::kMaxDatagram);
  }
}

Bus::~Bus() {
  for (auto& [token, s] : subs_)
    if (s->handle) lcm_unsubscribe(lcm_, s->handle);
  lcm_destroy(lcm_);
}

std::string Bus::url_text() const { return url_.empty() ? std::string("the default LCM URL") : url_; }

void Bus::PublishRaw(const std::string& channel, const void* data, int size) {
  if (lcm_publish(lcm_, channel.c_str(), data, static_cast<unsigned>(size)) != 0)
    throw RunError("LCM could not publish on " + channel + " (" + url_text() + ")");
}

int Bus::SubscribeRaw(const std::string& channel, std::function<void(const char*, const void*, int)> fn, bool prefix) {
  auto sub = std::make_unique<RawSub>();
  sub->bus = this;
  sub->channel = channel;
  sub->prefix = prefix;
  sub->fn = std::move(fn);
  if (!socket_) {
    // liblcm matches a channel as an anchored regular expression: a prefix is the prefix, then ".*".
    const std::string pattern = prefix ? channel + ".*" : channel;
    sub->handle = lcm_subscribe(lcm_, pattern.c_str(), &RawSub::Handle, sub.get());
    MRVS_CHECK(sub->handle != nullptr, "LCM subscribe failed for " + channel);
    lcm_subscription_set_queue_capacity(sub->handle, queue_capacity_);
  }
  const bool refilter = socket_ && !prefix;
  const int token = next_token_++;
  subs_[token] = std::move(sub);
  if (refilter) FilterForSubscriptions();
  return token;
}

void Bus::FilterForSubscriptions() {
  std::vector<std::string> channels;
  for (const auto& [token, s] : subs_)
    if (!s->prefix && std::find(channels.begin(), channels.end(), s->channel) == channels.end())
      channels.push_back(s->channel);
  socket_->SetFilter(ChannelFilter(channels));
}

void Bus::Unsubscribe(int token) {
  auto it = subs_.find(token);
  if (it == subs_.end()) return;
  if (it->second->handle) lcm_unsubscribe(lcm_, it->second->handle);
  subs_.erase(it);
  if (socket_) FilterForSubscriptions();
}

void Bus::CountForeignExcept(const std::string& own_prefix) {
  if (socket_) {
    // The own socket's filter keeps other runs' traffic out of the socket that HandleFor waits on; a
    // socket of its own, filtered to other runs' channels, has them counted without waking anyone.
    CountQueuedForeign();  // under the prefix until now
    own_prefix_ = own_prefix;
    if (own_prefix.empty()) {
      foreign_socket_.reset();
      return;
    }
    if (!foreign_socket_) foreign_socket_ = std::make_unique<UdpmSocket>(address_);
    foreign_socket_->SetFilter(PrefixFilter(kChannelPrefix, own_prefix, {kCameraCallChannel, kCameraOfferChannel}));
    return;
  }
  own_prefix_ = own_prefix;
  if (own_prefix.empty()) {
    Unsubscribe(foreign_token_);
    foreign_token_ = 0;
    return;
  }
  if (foreign_token_ != 0) return;
  // Every channel of the project.
  foreign_token_ = SubscribeRaw(
      kChannelPrefix,
      [this](const char* ch, const void*, int) {
        const std::string c(ch);
        if (c.compare(0, own_prefix_.size(), own_prefix_) == 0 || IsDiscoveryChannel(c)) return;
        ++foreign_messages_;
      },
      /*prefix=*/true);
}

void Bus::NoteBad(const std::string& channel, int size) {
  ++bad_messages_;
  ++bad_by_channel_[channel];
  last_bad_ = fmt::format("{} ({} bytes)", channel, size);
}

void Bus::CountQueuedForeign() {
  if (foreign_socket_) foreign_messages_ += foreign_socket_->DiscardQueued();
}

int64_t Bus::foreign_messages() {
  CountQueuedForeign();
  return foreign_messages_;
}

bool Bus::Wants(const char* channel) const {
  for (const auto& [token, s] : subs_)
    if (s->Matches(channel)) return true;
  return false;
}

bool Bus::HandleOwnSocket(int timeout_ms) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::max(0, timeout_ms));
  int wait_ms = std::max(0, timeout_ms);
  CountQueuedForeign();
  for (;;) {
    size_t n = 0;
    uint64_t sender = 0;
    const UdpmSocket::Got got = socket_->Receive(wait_ms, datagram_.data(), &n, &sender);
    if (got == UdpmSocket::Got::kInterrupted) return false;  // a signal: the caller polls its stop flag
    if (got == UdpmSocket::Got::kDatagram) {
      DatagramAssembler::Message m;
      if (assembler_->Add(sender, datagram_.data(), n, &m)) {
        // As liblcm: the message goes to every subscription on its channel; a subscriber may subscribe or
        // unsubscribe meanwhile, so each is looked up again by its token.
        matching_.clear();
        for (const auto& [token, s] : subs_)
          if (s->Matches(m.channel)) matching_.push_back(token);
        for (const int token : matching_) {
          const auto it = subs_.find(token);
          if (it != subs_.end()) it->second->Deliver(m.channel, m.data, static_cast<int>(m.size));
        }
        if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
        return true;
      }
    }
    // Datagrams that are there already are read even when the time is up (as liblcm has queued them).
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (got == UdpmSocket::Got::kTimeout && left <= 0) return false;
    wait_ms = static_cast<int>(std::max<int64_t>(0, left));
  }
}

bool Bus::HandleFor(int timeout_ms) {
  if (socket_) return HandleOwnSocket(timeout_ms);
  errno = 0;
  const int r = lcm_handle_timeout(lcm_, timeout_ms);
  if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
  if (r < 0 && errno == EINTR) return false;  // a signal (SIGINT/SIGTERM): the caller polls its stop flag
  if (r < 0) throw RunError("LCM failed while waiting for messages (" + url_text() + ")");
  return r > 0;
}

void CheckMulticastRoute(const std::string& url) {
  UdpmAddress address;
  if (!ParseUdpmUrl(url, &address)) return;
  const std::string& group = address.group;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(address.port));
  if (inet_pton(AF_INET, group.c_str(), &a.sin_addr) != 1) return;  // LCM reports a malformed URL itself
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return;
  const int r = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));  // a route lookup, nothing sent
  const int err = errno;
  ::close(fd);
  if (r != 0 && (err == ENETUNREACH || err == EHOSTUNREACH))
    throw RunError("no route to the multicast group " + group + " of " + (url.empty() ? "the default LCM URL" : url) +
                   ": add one (ip route add 224.0.0.0/4 dev lo for this host alone), or run inside scripts/netns.sh");
}

void CheckUrl(const std::string& url) {
  OwnSocketWanted(Bus::Receive::kFromEnvironment);  // a bad MRVS_LCM_RECEIVE: UserError
  if (url.empty() || url.rfind("udpm://", 0) == 0) return;
  if (url.rfind("memq://", 0) == 0)
    throw UserError("--lcm-url " + url +
                    ": memq:// carries messages only inside one process, and a run's camera and controller are "
                    "separate processes; use udpm://GROUP:PORT?ttl=N");
  throw UserError("--lcm-url " + url +
                  ": unsupported; use udpm://GROUP:PORT?ttl=N (UDP multicast) or leave it "
                  "out for LCM's default");
}

}  // namespace mrvs::messaging
