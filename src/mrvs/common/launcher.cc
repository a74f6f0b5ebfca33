#include "mrvs/common/launcher.h"

#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "mrvs/common/error.h"

namespace mrvs {

double CpuSec(const rusage& r) {
  return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}

CommandUsage::CommandUsage() {
  ::getrusage(RUSAGE_SELF, &self0_);
  ::getrusage(RUSAGE_CHILDREN, &children0_);
}

double CommandUsage::SelfCpuSec() const {
  rusage self{};
  ::getrusage(RUSAGE_SELF, &self);
  return CpuSec(self) - CpuSec(self0_);
}

double CommandUsage::TotalCpuSec() const {
  rusage children{};
  ::getrusage(RUSAGE_CHILDREN, &children);
  return SelfCpuSec() + CpuSec(children) - CpuSec(children0_);
}

long CommandUsage::SelfMaxRssKb() const {
  rusage self{};
  ::getrusage(RUSAGE_SELF, &self);
  return self.ru_maxrss;
}

RunLauncher::RunLauncher(bool with_loop_socket) {
  procs_.ChildrenDieWithThis();  // a run's processes do not outlive it
  if (!with_loop_socket) {
    ended_ = true;
    return;
  }
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw RunError(std::string("socketpair: ") + std::strerror(errno));
  near_fd_ = sv[0];
  far_fd_ = sv[1];
}

RunLauncher::~RunLauncher() {
  AbandonLoop();
  if (near_fd_ >= 0) ::close(near_fd_);
}

void RunLauncher::AbandonLoop() {
  if (far_fd_ >= 0) ::close(far_fd_);
  far_fd_ = -1;
}

ChildProcess& RunLauncher::Start(const std::string& name, const std::vector<std::string>& argv, bool loop) {
  MRVS_CHECK(!loop || far_fd_ >= 0, "RunLauncher: a loop process without a loop socket, or a second one");
  try {
    ChildProcess& c = procs_.Start(name, argv, "", /*forward_stderr=*/true, /*stdin_pipe=*/false, loop ? far_fd_ : -1);
    if (loop) AbandonLoop();  // the loop process's copy is the only one left: its end reaches NextWord
    processes_.push_back(&c);
    return c;
  } catch (...) {
    AbandonLoop();  // the run will not go on: a thread waiting for a word hears the end
    throw;
  }
}

LoopWord RunLauncher::NextWord() {
  const std::lock_guard<std::mutex> lock(word_mutex_);
  if (ended_) return LoopWord::kEnded;
  char byte = 0;
  ssize_t n = 0;
  while ((n = ::recv(near_fd_, &byte, 1, 0)) < 0 && errno == EINTR) {
  }
  if (n == 1 && byte == 'L') return LoopWord::kLoopBegun;
  if (n == 1 && byte == 'F') return LoopWord::kFilesWritten;
  ended_ = true;  // its end, an error, or a byte that is not a word: nothing more to wait for
  return LoopWord::kEnded;
}

void RunLauncher::Wait(double grace_sec, const std::atomic<bool>& stop, int (*stop_signal)()) {
  procs_.WaitAll(processes_, grace_sec, stop, stop_signal);
}

bool RunLauncher::ok() const {
  return std::all_of(processes_.begin(), processes_.end(), [](const ChildProcess* c) { return c->ok(); });
}

std::string RunLauncher::Failure() const {
  std::vector<ChildProcess*> by_end = processes_;
  std::sort(by_end.begin(), by_end.end(), [](auto* a, auto* b) { return a->end_order < b->end_order; });
  std::string failure;
  for (const ChildProcess* c : by_end) {
    if (c->ok()) continue;
    if (!failure.empty()) failure += "; ";
    failure += c->name + " " + c->HowEnded() + (c->last_line.empty() ? "" : ": " + c->last_line);
  }
  return failure;
}

}  // namespace mrvs
