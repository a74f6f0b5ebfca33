#include "mrvs/common/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "mrvs/common/error.h"

namespace mrvs {

namespace {

// The command line of process `pid`, its arguments joined by spaces ("" when it has ended).
std::string CommandLine(long pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  while (!text.empty() && text.back() == '\0') text.pop_back();
  for (char& c : text)
    if (c == '\0') c = ' ';
  // Its program by name only: the folder's user knows the binaries, not where they were built.
  const size_t space = text.find(' ');
  const size_t slash = text.rfind('/', space == std::string::npos ? text.size() : space);
  if (slash != std::string::npos) text.erase(0, slash + 1);
  return text.size() > 200 ? text.substr(0, 200) + " ..." : text;
}

}  // namespace

std::string LockHolder(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "another process";
  // /proc/locks: "1: FLOCK  ADVISORY  WRITE 1234 08:01:5678 0 EOF" (pid, major:minor in hex, inode).
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    std::istringstream in(line);
    std::string index, kind, mode, access, id;
    long pid = 0;
    if (!(in >> index >> kind) || kind != "FLOCK" || !(in >> mode >> access >> pid >> id)) continue;
    unsigned major = 0, minor = 0;
    unsigned long long inode = 0;
    if (std::sscanf(id.c_str(), "%x:%x:%llu", &major, &minor, &inode) != 3) continue;
    if (inode != st.st_ino || major != ::major(st.st_dev) || minor != ::minor(st.st_dev)) continue;
    const std::string cmd = CommandLine(pid);
    if (cmd.empty())
      return "the processes started by pid " + std::to_string(pid) + " (which has ended; they still run)";
    return cmd + " (pid " + std::to_string(pid) + ")";
  }
  return "another process";
}

FolderLock FolderLock::Take(const std::string& dir) {
  // Not O_CLOEXEC: the processes this one starts hold the folder with it.
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) throw RunError("cannot open the folder " + dir + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err != EWOULDBLOCK) throw RunError("cannot lock the folder " + dir + ": " + std::strerror(err));
    throw UserError(dir + " is in use by " + LockHolder(dir) + "; wait for it to end or give another --out");
  }
  return FolderLock(fd);
}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace mrvs
