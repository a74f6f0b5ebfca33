#pragma once
// Puts the calling process in a network namespace of its own whose loopback carries multicast, as
// scripts/netns.sh does for the e2e tests (ip link set lo up; ip route add 224.0.0.0/4 dev lo), so that a
// test can use LCM's udpm:// without reaching the machine's interfaces. Once per process; "" when done,
// else why not. Not root: in a user namespace of its own too, mapping the caller to root there.
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

namespace mrvs::test {

inline std::string EnterPrivateNetwork() {
  static const std::string error = []() -> std::string {
    if (::unshare(CLONE_NEWNET) != 0) {
      const uid_t uid = ::getuid();
      const gid_t gid = ::getgid();
      if (::unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0)
        return std::string("unshare(CLONE_NEWNET) failed: ") + std::strerror(errno);
      auto write = [](const char* path, const std::string& text) {
        std::ofstream f(path);
        f << text;
        return static_cast<bool>(f.flush());
      };
      if (!write("/proc/self/setgroups", "deny") || !write("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1") ||
          !write("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1"))
        return "cannot map the user into the new user namespace";
    }
    if (std::system("ip link set lo up && ip route add 224.0.0.0/4 dev lo") != 0)
      return "ip link set lo up / ip route add 224.0.0.0/4 dev lo failed in the new network namespace";
    return "";
  }();
  return error;
}

}  // namespace mrvs::test
