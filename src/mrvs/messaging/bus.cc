#include "mrvs/messaging/bus.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include <fmt/core.h>

#include "mrvs/messaging/channels.h"

namespace mrvs::messaging {

struct Bus::RawSub {
  Bus* bus = nullptr;
  std::function<void(const char*, const void*, int)> fn;
  lcm_subscription_t* handle = nullptr;
  static void Handle(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
    auto* self = static_cast<RawSub*>(user);
    if (self->bus->pending_) return;  // the first failure wins; HandleFor rethrows it
    try {
      self->fn(channel, rbuf->data, static_cast<int>(rbuf->data_size));
    } catch (...) {  // never into LCM's C code
      self->bus->pending_ = std::current_exception();
    }
  }
};

Bus::Bus(const std::string& url, int queue_capacity) : url_(url), queue_capacity_(queue_capacity) {
  CheckMulticastRoute(url);
  lcm_ = lcm_create(url.empty() ? nullptr : url.c_str());
  if (!lcm_)
    throw RunError("cannot start LCM on " + url_text() +
                   " (for UDP multicast the interface needs a route: ip route add 224.0.0.0/4 dev lo)");
}

Bus::~Bus() {
  for (auto& [token, s] : subs_) lcm_unsubscribe(lcm_, s->handle);
  lcm_destroy(lcm_);
}

std::string Bus::url_text() const { return url_.empty() ? std::string("the default LCM URL") : url_; }

void Bus::PublishRaw(const std::string& channel, const void* data, int size) {
  if (lcm_publish(lcm_, channel.c_str(), data, static_cast<unsigned>(size)) != 0)
    throw RunError("LCM could not publish on " + channel + " (" + url_text() + ")");
}

int Bus::SubscribeRaw(const std::string& channel, std::function<void(const char*, const void*, int)> fn) {
  auto sub = std::make_unique<RawSub>();
  sub->bus = this;
  sub->fn = std::move(fn);
  sub->handle = lcm_subscribe(lcm_, channel.c_str(), &RawSub::Handle, sub.get());
  MRVS_CHECK(sub->handle != nullptr, "LCM subscribe failed for " + channel);
  lcm_subscription_set_queue_capacity(sub->handle, queue_capacity_);
  const int token = next_token_++;
  subs_[token] = std::move(sub);
  return token;
}

void Bus::Unsubscribe(int token) {
  auto it = subs_.find(token);
  if (it == subs_.end()) return;
  lcm_unsubscribe(lcm_, it->second->handle);
  subs_.erase(it);
}

void Bus::CountForeignExcept(const std::string& own_prefix) {
  own_prefix_ = own_prefix;
  if (own_prefix.empty()) {
    Unsubscribe(foreign_token_);
    foreign_token_ = 0;
    return;
  }
  if (foreign_token_ != 0) return;
  // LCM matches a subscription's channel as an anchored regular expression: every project channel.
  foreign_token_ = SubscribeRaw(std::string(kChannelPrefix) + ".*", [this](const char* ch, const void*, int) {
    const std::string c(ch);
    if (c.compare(0, own_prefix_.size(), own_prefix_) == 0 || IsDiscoveryChannel(c)) return;
    ++foreign_messages_;
  });
}

void Bus::NoteBad(const std::string& channel, int size) {
  ++bad_messages_;
  ++bad_by_channel_[channel];
  last_bad_ = fmt::format("{} ({} bytes)", channel, size);
}

bool Bus::HandleFor(int timeout_ms) {
  errno = 0;
  const int r = lcm_handle_timeout(lcm_, timeout_ms);
  if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
  if (r < 0 && errno == EINTR) return false;  // a signal (SIGINT/SIGTERM): the caller polls its stop flag
  if (r < 0) throw RunError("LCM failed while waiting for messages (" + url_text() + ")");
  return r > 0;
}

namespace {

// The group and port of a udpm:// URL ("" = LCM's default); false for another kind of URL.
bool ParseUdpm(const std::string& url, std::string* group, int* port) {
  std::string u = url;
  if (u.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    u = env && *env ? env : "udpm://239.255.76.67:7667";
  }
  if (u.rfind("udpm://", 0) != 0) return false;
  const std::string rest = u.substr(7, u.find('?') == std::string::npos ? std::string::npos : u.find('?') - 7);
  const size_t colon = rest.find(':');
  *group = rest.substr(0, colon);
  *port = colon == std::string::npos ? 7667 : std::atoi(rest.c_str() + colon + 1);
  return true;
}

}  // namespace

int UdpmPort(const std::string& url) {
  std::string group;
  int port = 0;
  return ParseUdpm(url, &group, &port) ? port : 0;
}

bool HoldsUdpSocketOnPort(int pid, int port) {
  // /proc/net/udp: "sl local_address rem_address st tx_queue:rx_queue tr:tm->when retrnsmt uid timeout inode",
  // addresses as hex IP:PORT.
  std::ifstream udp("/proc/net/udp");
  if (!udp) return false;
  std::set<std::string> inodes;
  std::string line;
  std::getline(udp, line);  // the header
  while (std::getline(udp, line)) {
    std::istringstream in(line);
    std::string sl, local, remote, st, queues, timer, retr, uid, timeout, inode;
    if (!(in >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode)) continue;
    const size_t colon = local.find(':');
    if (colon == std::string::npos) continue;
    if (std::strtol(local.c_str() + colon + 1, nullptr, 16) == port) inodes.insert("socket:[" + inode + "]");
  }
  if (inodes.empty()) return false;
  std::error_code ec;
  for (std::filesystem::directory_iterator it("/proc/" + std::to_string(pid) + "/fd", ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::filesystem::path target = std::filesystem::read_symlink(it->path(), ec);
    if (!ec && inodes.count(target.string())) return true;
    ec.clear();
  }
  return false;
}

void CheckMulticastRoute(const std::string& url) {
  std::string group;
  int port = 0;
  if (!ParseUdpm(url, &group, &port)) return;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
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
