#pragma once
// Real failures for the tests of what a writer does when the system refuses it: a forked child (to be
// killed, or to run under its own limits or mounts), a file size limit, a small or read-only file
// system, and a disk filled up, each of which root cannot write past either. Header-only.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "mrvs/test/test_util.h"

namespace mrvs::test {

/// Runs `fn` in a forked child and returns the text it returned (or "exception: WHAT"), passed back
/// through a pipe, with the child's exit status. The child ends with _exit: no gtest teardown there.
inline std::pair<int, std::string> InChild(const std::function<std::string()>& fn) {
  int fds[2];
  if (::pipe(fds) != 0) return {-1, "no pipe"};
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::string out;
    try {
      out = fn();
    } catch (const std::exception& e) {
      out = std::string("exception: ") + e.what();
    }
    const char* p = out.data();
    size_t left = out.size();
    while (left > 0) {
      const ssize_t n = ::write(fds[1], p, left);
      if (n <= 0) break;
      p += n;
      left -= static_cast<size_t>(n);
    }
    _exit(0);
  }
  ::close(fds[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof(buf))) > 0;) out.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {status, out};
}

/// Runs `fn` in a child process whose files may not grow past `max_bytes` (RLIMIT_FSIZE): a write past
/// it fails with EFBIG, for root too, after the file was created.
inline std::string WithFileSizeLimit(size_t max_bytes, const std::function<std::string()>& fn) {
  const auto [status, out] = InChild([&] {
    ::signal(SIGXFSZ, SIG_IGN);  // EFBIG from write(2) instead of the signal
    const rlimit limit{static_cast<rlim_t>(max_bytes), static_cast<rlim_t>(max_bytes)};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return std::string("setrlimit failed");
    return fn();
  });
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  return out;
}

enum class Mount { kSmall, kReadOnly };

/// Runs `fn(dir)` in a child process that has its own mount namespace, where `dir` is a new tmpfs of
/// `size_kib` (kSmall: a disk that fills up, for root too) or a read-only tmpfs (kReadOnly). Returns the
/// text `fn` returned; nullopt when this process may not make a mount namespace (not root).
inline std::optional<std::string> InOwnMount(Mount kind, int size_kib,
                                             const std::function<std::string(const std::string&)>& fn) {
  const std::string dir = FreshDir("_mnt");
  constexpr const char* kNoNamespace = "\x01no mount namespace";
  const auto [status, out] = InChild([&] {
    if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0)
      return std::string(kNoNamespace);
    const std::string options = "size=" + std::to_string(size_kib) + "k";
    const unsigned long flags = kind == Mount::kReadOnly ? MS_RDONLY : 0;
    if (::mount("tmpfs", dir.c_str(), "tmpfs", flags, options.c_str()) != 0) return std::string(kNoNamespace);
    return fn(dir);
  });
  std::filesystem::remove_all(dir);
  if (out == kNoNamespace) return std::nullopt;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  return out;
}

/// Fills the file system holding `dir` (a file of zeros until ENOSPC).
inline void FillUp(const std::string& dir) {
  const int fd = ::open((dir + "/filler").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  static const char zeros[4096] = {};
  while (::write(fd, zeros, sizeof(zeros)) > 0) {
  }
  ::close(fd);
}

}  // namespace mrvs::test
