#include "mrvs/messaging/bus.h"

#include <cerrno>

#include "mrvs/common/error.h"

namespace mrvs::messaging {

struct Bus::RawSub {
  std::function<void(const void*, int)> fn;
  lcm_subscription_t* handle = nullptr;
  static void Handle(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* user) {
    static_cast<RawSub*>(user)->fn(rbuf->data, static_cast<int>(rbuf->data_size));
  }
};

Bus::Bus(const std::string& url, int queue_capacity) : url_(url), queue_capacity_(queue_capacity) {
  lcm_ = lcm_create(url.empty() ? nullptr : url.c_str());
  if (!lcm_)
    throw RunError("cannot start LCM on '" + (url.empty() ? std::string("the default URL") : url) +
                   "' (for UDP multicast the loopback needs a route: ip route add 224.0.0.0/4 dev lo)");
}

Bus::~Bus() {
  for (auto& s : subs_) lcm_unsubscribe(lcm_, s->handle);
  lcm_destroy(lcm_);
}

void Bus::PublishRaw(const std::string& channel, const void* data, int size) {
  if (lcm_publish(lcm_, channel.c_str(), data, static_cast<unsigned>(size)) != 0)
    throw RunError("LCM could not publish on " + channel + " (" + url_ + ")");
}

void Bus::SubscribeRaw(const std::string& channel, std::function<void(const void*, int)> fn) {
  auto sub = std::make_unique<RawSub>();
  sub->fn = std::move(fn);
  sub->handle = lcm_subscribe(lcm_, channel.c_str(), &RawSub::Handle, sub.get());
  MRVS_CHECK(sub->handle != nullptr, "LCM subscribe failed for " + channel);
  lcm_subscription_set_queue_capacity(sub->handle, queue_capacity_);
  subs_.push_back(std::move(sub));
}

void Bus::NoteBad(const std::string& channel, int size) {
  ++bad_messages_;
  last_bad_ = channel + " (" + std::to_string(size) + " bytes)";
}

bool Bus::HandleFor(int timeout_ms) {
  errno = 0;
  const int r = lcm_handle_timeout(lcm_, timeout_ms);
  if (r < 0 && errno == EINTR) return false;  // a signal (SIGINT/SIGTERM): the caller polls its stop flag
  if (r < 0)
    throw RunError("LCM failed while waiting for messages (" + (url_.empty() ? std::string("default URL") : url_) + ")");
  return r > 0;
}

}  // namespace mrvs::messaging
