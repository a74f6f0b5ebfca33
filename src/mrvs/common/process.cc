#include "mrvs/common/process.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/launcher.h"

extern char** environ;

namespace mrvs {

namespace {

using Clock = std::chrono::steady_clock;

// "mrvs_camera: error: the controller ..." -> "the controller ...".
std::string WithoutPrefix(const std::string& line, const std::string& name) {
  for (const std::string& p : {name + ": error: ", name + ": "})
    if (line.compare(0, p.size(), p) == 0) return line.substr(p.size());
  return line;
}

// A file descriptor that becomes readable when process `pid` (a child not yet waited for) ends; -1 where
// the kernel has no pidfd_open (before Linux 5.3): the waits then only time out.
int PidFd(pid_t pid) {
#ifdef SYS_pidfd_open
  const long fd = ::syscall(SYS_pidfd_open, pid, 0);
  if (fd >= 0) {
    ::fcntl(static_cast<int>(fd), F_SETFD, FD_CLOEXEC);
    return static_cast<int>(fd);
  }
#endif
  (void)pid;
  return -1;
}

void WriteAll(int fd, const char* data, size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return;  // our own stderr is gone: nothing better to do
    data += w;
    n -= static_cast<size_t>(w);
  }
}

}  // namespace

std::string SignalName(int sig) {
  switch (sig) {
    case SIGKILL:
      return "SIGKILL";
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGSEGV:
      return "SIGSEGV";
    case SIGABRT:
      return "SIGABRT";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGPIPE:
      return "SIGPIPE";
    case SIGHUP:
      return "SIGHUP";
    default:
      return fmt::format("signal {}", sig);
  }
}

std::string ChildProcess::HowEnded() const {
  if (!done) return "running";
  if (signal) return "killed by " + SignalName(signal);
  return fmt::format("exit {}", exit_code);
}

Supervisor::~Supervisor() {
  for (auto& c : children_) {
    if (!c->done && c->pid > 0) {
      ::kill(c->pid, SIGKILL);
      Reap(*c, true);
    }
    if (c->stderr_fd >= 0) ::close(c->stderr_fd);
    if (c->stdin_fd >= 0) ::close(c->stdin_fd);
    if (c->pid_fd >= 0) ::close(c->pid_fd);
  }
}

bool Supervisor::WriteStdin(ChildProcess& c, const std::string& text) {
  if (c.stdin_fd < 0) return false;
  // A child that has ended makes this EPIPE; SIGPIPE would end this process instead: block it meanwhile.
  sigset_t pipe_signal, old;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &old);
  size_t done = 0;
  bool ok = true;
  while (done < text.size()) {
    const ssize_t w = ::write(c.stdin_fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      ok = false;
      break;
    }
    done += static_cast<size_t>(w);
  }
  if (!ok) {  // consume the pending SIGPIPE before unblocking it
    const struct timespec zero = {0, 0};
    sigtimedwait(&pipe_signal, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

void Supervisor::CloseStdin(ChildProcess& c) {
  if (c.stdin_fd >= 0) ::close(c.stdin_fd);
  c.stdin_fd = -1;
}

ChildProcess& Supervisor::Start(const std::string& name, const std::vector<std::string>& argv,
                                const std::string& stdout_path, bool forward_stderr, bool stdin_pipe, int pass_fd) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw RunError("cannot start " + name + ": pipe: " + std::strerror(errno));
  int in[2] = {-1, -1};
  if (stdin_pipe && ::pipe2(in, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw RunError("cannot start " + name + ": pipe: " + std::strerror(e));
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDERR_FILENO);
  if (stdin_pipe) posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
  if (pass_fd >= 0) posix_spawn_file_actions_adddup2(&fa, pass_fd, kPassedFd);  // dup2 clears its close-on-exec
  if (!stdout_path.empty())
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t none, def;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);
  sigaddset(&def, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &def);
  std::vector<char*> a;
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  pid_t pid = -1;
  // The environment, with the launcher's pid for a child that dies with it.
  std::vector<std::string> env_text;
  std::vector<char*> env;
  const std::string var = std::string(kLauncherPidVar) + "=";
  for (char** e = environ; *e; ++e)
    if (!die_with_this_ || std::strncmp(*e, var.c_str(), var.size()) != 0) env.push_back(*e);
  if (die_with_this_) {
    env_text.push_back(var + std::to_string(::getpid()));
    env.push_back(env_text.back().data());
  }
  env.push_back(nullptr);
  const int err = posix_spawn(&pid, a[0], &fa, &attr, a.data(), env.data());
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  ::close(fds[1]);
  if (stdin_pipe) ::close(in[0]);
  if (err != 0) {
    ::close(fds[0]);
    if (stdin_pipe) ::close(in[1]);
    throw RunError("cannot start " + name + " (" + argv[0] + "): " + std::strerror(err));
  }
  ::fcntl(fds[0], F_SETFL, O_NONBLOCK);
  auto c = std::make_unique<ChildProcess>();
  c->name = name;
  c->pid = pid;
  c->stderr_fd = fds[0];
  c->stdin_fd = in[1];
  c->pid_fd = PidFd(pid);
  c->forward = forward_stderr;
  children_.push_back(std::move(c));
  return *children_.back();
}

void Supervisor::Pump(int timeout_ms) {
  std::vector<pollfd> p;
  std::vector<ChildProcess*> who;
  for (auto& c : children_)
    if (c->stderr_fd >= 0) {
      p.push_back({c->stderr_fd, POLLIN, 0});
      who.push_back(c.get());
    }
  const size_t n_pipes = p.size();
  for (auto& c : children_)  // an end wakes the wait even when the child's stderr is shared or closed early
    if (!c->done && c->pid_fd >= 0) p.push_back({c->pid_fd, POLLIN, 0});
  if (p.empty()) {
    ::poll(nullptr, 0, timeout_ms);
    return;
  }
  if (::poll(p.data(), p.size(), timeout_ms) <= 0) return;
  for (size_t i = 0; i < n_pipes; ++i)
    if (p[i].revents & (POLLIN | POLLHUP | POLLERR)) ReadStderr(*who[i]);
}

void Supervisor::ReadStderr(ChildProcess& c) {
  char buf[4096];
  while (c.stderr_fd >= 0) {
    const ssize_t n = ::read(c.stderr_fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;  // EAGAIN: all read for now
    if (n == 0) {      // the child (and whatever inherited its stderr) closed it
      if (!c.partial.empty()) {
        if (c.forward) {
          WriteAll(STDERR_FILENO, c.partial.data(), c.partial.size());
          WriteAll(STDERR_FILENO, "\n", 1);
        }
        c.last_line = WithoutPrefix(c.partial, c.name);
        c.partial.clear();
      }
      ::close(c.stderr_fd);
      c.stderr_fd = -1;
      break;
    }
    c.partial.append(buf, static_cast<size_t>(n));
    size_t nl;
    while ((nl = c.partial.find('\n')) != std::string::npos) {
      const std::string line = c.partial.substr(0, nl);
      if (c.forward) WriteAll(STDERR_FILENO, c.partial.data(), nl + 1);
      c.partial.erase(0, nl + 1);
      if (line.find_first_not_of(" \t\r") != std::string::npos) c.last_line = WithoutPrefix(line, c.name);
    }
  }
}

bool Supervisor::Reap(ChildProcess& c, bool block) {
  if (c.done) return true;
  int st = 0;
  struct rusage ru {};
  pid_t r;
  do {
    r = ::wait4(c.pid, &st, block ? 0 : WNOHANG, &ru);
  } while (r < 0 && errno == EINTR);
  if (r != c.pid) return false;
  c.done = true;
  if (c.pid_fd >= 0) {
    ::close(c.pid_fd);
    c.pid_fd = -1;
  }
  ReadStderr(c);  // what it wrote before it ended (a process that inherited the pipe may write more)
  c.cpu_sec = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  c.max_rss_kb = ru.ru_maxrss;
  c.end_order = ++ended_;
  if (WIFSIGNALED(st))
    c.signal = WTERMSIG(st);
  else
    c.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return true;
}

void Supervisor::Poll(int timeout_ms) {
  Pump(timeout_ms);
  for (auto& c : children_) Reap(*c, false);
}

void Supervisor::Signal(ChildProcess& c, int sig) {
  if (!c.done && c.pid > 0) ::kill(c.pid, sig);
}

void Supervisor::WaitAll(const std::vector<ChildProcess*>& children, double grace_sec, const std::atomic<bool>& stop,
                         int (*stop_signal)(), const std::function<void(ChildProcess&)>& on_end) {
  bool forwarded = false, failed = false, termed = false;
  Clock::time_point failed_at{};
  std::vector<bool> told(children.size(), false);  // on_end called
  while (true) {
    Pump(20);
    bool all = true;
    for (size_t i = 0; i < children.size(); ++i) {
      ChildProcess* c = children[i];
      if (!Reap(*c, false)) {
        all = false;
        continue;
      }
      if (!c->ok() && !failed) {
        failed = true;
        failed_at = Clock::now();
      }
      if (on_end && !told[i]) {
        told[i] = true;
        on_end(*c);
      }
    }
    if (all) break;
    if (stop.load() && !forwarded) {
      const int sig = stop_signal ? stop_signal() : 0;
      for (ChildProcess* c : children) Signal(*c, sig > 0 ? sig : SIGINT);
      forwarded = true;
      if (!failed) {
        failed = true;
        failed_at = Clock::now();
      }
    }
    if (failed) {
      const double since = std::chrono::duration<double>(Clock::now() - failed_at).count();
      if (since > grace_sec && !termed) {
        for (ChildProcess* c : children) Signal(*c, SIGTERM);
        termed = true;
      }
      if (since > grace_sec + grace::kTermToKillSec)
        for (ChildProcess* c : children) Signal(*c, SIGKILL);
    }
  }
  // What they wrote last: all of it is in their pipes now that they have ended (a grandchild may keep a
  // pipe open: read what is there, do not wait for it).
  for (int i = 0; i < 5; ++i) {
    const bool open =
        std::any_of(children.begin(), children.end(), [](const ChildProcess* c) { return c->stderr_fd >= 0; });
    if (!open) break;
    Pump(0);
  }
}

void PreferHugePagesInChildren() { ::setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", /*overwrite=*/0); }

std::string PrefaultLibrariesInChildren() {
  if (std::getenv("LD_AUDIT") != nullptr) return "";
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n <= 0) return "";
  std::string path(exe, static_cast<size_t>(n));
  const size_t bin = path.rfind('/');
  if (bin == std::string::npos) return "";
  path.resize(bin);  // <bin>
  path += "/../libexec/mrvs/mrvs_prefault.so";
  if (path.find(':') != std::string::npos || ::access(path.c_str(), R_OK) != 0) return "";
  ::setenv("LD_AUDIT", path.c_str(), /*overwrite=*/0);
  return path;
}

void DieWithLauncher() {
  const char* text = std::getenv(kLauncherPidVar);
  if (!text) return;
  const long launcher = std::strtol(text, nullptr, 10);
  ::unsetenv(kLauncherPidVar);
  if (launcher <= 0) return;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  // Ended between our start and the line above: we were handed to another parent, and no signal comes.
  if (::getppid() != static_cast<pid_t>(launcher)) ::raise(SIGTERM);
}

ChildProcess RunCaptured(const std::string& name, const std::vector<std::string>& argv, std::string* out) {
  char path[] = "/tmp/mrvs_capture_XXXXXX";
  const int fd = ::mkstemp(path);
  if (fd < 0) throw RunError("cannot start " + name + ": no temporary file: " + std::strerror(errno));
  ::close(fd);
  ChildProcess result;
  {
    Supervisor s;
    ChildProcess& c = s.Start(name, argv, path, /*forward_stderr=*/false);
    const std::atomic<bool> never{false};
    s.WaitAll({&c}, 1e9, never, nullptr);
    result = c;
    result.stderr_fd = result.stdin_fd = result.pid_fd = -1;  // closed with the Supervisor
  }
  if (out) {
    out->clear();
    if (std::FILE* f = std::fopen(path, "rb")) {
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) out->append(buf, n);
      std::fclose(f);
    }
  }
  ::unlink(path);
  return result;
}

}  // namespace mrvs
