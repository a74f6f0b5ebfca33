#include "mrvs/messaging/log_recorder.h"

#include <linux/sock_diag.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/error.h"

namespace mrvs::messaging {

namespace {

using Clock = std::chrono::steady_clock;

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

int64_t WallUtime() {
  timeval tv{};
  ::gettimeofday(&tv, nullptr);
  return int64_t{tv.tv_sec} * 1000000 + tv.tv_usec;
}

}  // namespace

bool DatagramSeqno(const uint8_t* p, size_t n, uint32_t* seqno) {
  if (n < 8) return false;
  *seqno = (uint32_t{p[4]} << 24) | (uint32_t{p[5]} << 16) | (uint32_t{p[6]} << 8) | uint32_t{p[7]};
  return true;
}

LogRecorder::LogRecorder(const std::string& url, const std::string& channel_prefix, const std::string& path)
    : prefix_(channel_prefix), path_(path), assembler_([](const char*) { return true; }) {
  UdpmAddress address;
  if (!ParseUdpmUrl(url, &address))
    throw UserError("cannot record the LCM log from " + url + ": only udpm:// URLs carry a run");
  log_ = lcm_eventlog_create(path.c_str(), "w");
  if (!log_) throw RunError("cannot write the LCM log " + path + ": " + std::strerror(errno));
  try {
    socket_ = std::make_unique<UdpmSocket>(address);
    const int fd = socket_->fd();
    // As large as the process may have it: past rmem_max with CAP_NET_ADMIN, else up to rmem_max.
    int want = kReceiveBufferBytes;
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &want, sizeof want) != 0)
      (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &want, sizeof want);
    int got = 0;
    socklen_t len = sizeof got;
    if (::getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &got, &len) == 0) counts_.receive_buffer_bytes = got;
    const int one = 1;
    (void)::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);  // without it: the time it is read
    // Every datagram (the socket began with a filter that keeps none; what it refused is in the drop
    // counter already, and counted from here on).
    socket_->SetFilter({BPF_STMT(BPF_RET | BPF_K, 0xFFFFFFFFu)});
    drops_at_start_ = SocketDrops();
  } catch (...) {
    lcm_eventlog_destroy(log_);
    throw;
  }
  thread_ = std::thread([this] { Loop(); });
}

LogRecorder::~LogRecorder() {
  if (!finished_) Finish(0.0, 0.0);
}

int64_t LogRecorder::SocketDrops() const {
  uint32_t mem[SK_MEMINFO_VARS] = {};
  socklen_t len = sizeof mem;
  if (::getsockopt(socket_->fd(), SOL_SOCKET, SO_MEMINFO, mem, &len) != 0 || len <= SK_MEMINFO_DROPS * sizeof(uint32_t))
    return 0;
  return mem[SK_MEMINFO_DROPS];
}

void LogRecorder::Take(uint64_t sender, const uint8_t* datagram, size_t n, int64_t utime) {
  DatagramAssembler::Message m;
  const bool whole = assembler_.Add(sender, datagram, n, &m);
  uint32_t seqno = 0;
  if (!whole || !DatagramSeqno(datagram, n, &seqno)) return;
  // Each LCM instance numbers the messages it publishes, one after the other (a fragmented message's
  // fragments share its number): a jump is that many messages that never came.
  auto [it, first] = senders_.try_emplace(sender);
  Sender& s = it->second;
  const int32_t ahead = static_cast<int32_t>(seqno - s.next);  // modulo 2^32
  if (first || ahead >= 0) {
    if (!first) s.missing += ahead;
    s.next = seqno + 1;
  } else if (s.missing > 0) {
    --s.missing;  // one that came late, after a later one (not on loopback; on a network it may)
  }
  const bool ours = std::strncmp(m.channel, prefix_.c_str(), prefix_.size()) == 0;
  int64_t missing = 0;
  for (const auto& [key, v] : senders_) missing += v.missing;
  if (ours) {
    lcm_eventlog_event_t e{};
    e.timestamp = utime;
    e.channellen = static_cast<int32_t>(std::strlen(m.channel));
    e.datalen = static_cast<int32_t>(m.size);
    e.channel = const_cast<char*>(m.channel);
    e.data = const_cast<uint8_t*>(m.data);
    if (lcm_eventlog_write_event(log_, &e) != 0) throw RunError("cannot write the LCM log " + path_);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  counts_.missing = missing;
  counts_.malformed = assembler_.malformed();
  if (ours) {
    ++counts_.messages;
    ++counts_.by_channel[m.channel];
  }
}

void LogRecorder::Loop() {
  std::vector<uint8_t> buffer(UdpmSocket::kMaxDatagram);
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  int64_t last_datagram_ns = NowNs();
  bool dirty = false;  // events written since the last flush
  try {
    for (;;) {
      sockaddr_in from{};
      iovec iov{buffer.data(), buffer.size()};
      msghdr msg{};
      msg.msg_name = &from;
      msg.msg_namelen = sizeof from;
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t r = ::recvmsg(socket_->fd(), &msg, MSG_DONTWAIT);
      if (r >= 0) {
        int64_t utime = 0;
        for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
          if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
            timespec ts{};
            std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
            utime = int64_t{ts.tv_sec} * 1000000 + ts.tv_nsec / 1000;
          }
        if (utime == 0) utime = WallUtime();
        const uint64_t sender = (uint64_t{ntohl(from.sin_addr.s_addr)} << 16) | ntohs(from.sin_port);
        Take(sender, buffer.data(), static_cast<size_t>(r), utime);
        last_datagram_ns = NowNs();
        dirty = true;
        continue;
      }
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK)
        throw RunError(fmt::format("the LCM log's socket failed: {}", std::strerror(errno)));
      // Nothing queued: what is written reaches the file (a launcher killed later loses none of it).
      if (dirty && std::fflush(log_->f) != 0) throw RunError("cannot write the LCM log " + path_);
      dirty = false;
      const int64_t now = NowNs();
      if (finishing_.load()) {
        if (now - last_datagram_ns >= static_cast<int64_t>(idle_sec_.load() * 1e9) || now >= deadline_ns_.load()) break;
      }
      pollfd p{socket_->fd(), POLLIN, 0};
      (void)::poll(&p, 1, finishing_.load() ? 5 : 100);
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    counts_.error = e.what();
  }
}

LogCounts LogRecorder::Finish(double idle_sec, double max_wait_sec) {
  MRVS_CHECK(!finished_, "LogRecorder::Finish twice");
  finished_ = true;
  idle_sec_.store(idle_sec);
  deadline_ns_.store(NowNs() + static_cast<int64_t>(max_wait_sec * 1e9));
  finishing_.store(true);
  thread_.join();
  const int64_t drops = SocketDrops() - drops_at_start_;
  const bool flushed = std::fflush(log_->f) == 0;
  lcm_eventlog_destroy(log_);
  log_ = nullptr;
  std::lock_guard<std::mutex> lock(mutex_);
  counts_.kernel_drops = drops;
  if (!flushed && counts_.error.empty()) counts_.error = "cannot write the LCM log " + path_;
  return counts_;
}

LogCounts LogRecorder::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

}  // namespace mrvs::messaging
