// The launchers' rtld-audit module (src/mrvs/common/prefault_audit.cc) and the function that names it for
// their children.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "mrvs/common/process.h"
#include "mrvs/test/test_util.h"

namespace mrvs {
namespace {

namespace fs = std::filesystem;

const std::string kModule = MRVS_BINARY_DIR "/libexec/mrvs/mrvs_prefault.so";
const std::string kProbe = MRVS_BINARY_DIR "/tests/mrvs_prefault_probe";
const std::string kProbeLib = MRVS_BINARY_DIR "/tests/libmrvs_prefault_probe_lib.so";

// Resident pages of the probe library's untouched 1 MiB .bss, and its pages, with LD_AUDIT as given
// (nullptr: unset).
std::pair<int, int> ProbeResident(const char* ld_audit) {
  std::vector<std::string> argv = {"/usr/bin/env"};
  if (ld_audit)
    argv.push_back(std::string("LD_AUDIT=") + ld_audit);
  else
    argv.insert(argv.end(), {"-u", "LD_AUDIT"});
  argv.insert(argv.end(), {kProbe, kProbeLib});
  std::string out;
  const ChildProcess c = RunCaptured("prefault_probe", argv, &out);
  EXPECT_TRUE(c.ok()) << c.last_line;
  std::istringstream in(out);
  int resident = -1, pages = -1;
  in >> resident >> pages;
  return {resident, pages};
}

// Whether this kernel populates a range on request (MADV_POPULATE_WRITE, Linux 5.14); before it, the
// module's request is refused and the pages fault in as they would without it.
bool KernelPopulates() {
  const size_t len = 4096;
  void* p = ::mmap(nullptr, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return false;
  const bool ok = ::madvise(p, len, 23 /* MADV_POPULATE_WRITE */) == 0;
  ::munmap(p, len);
  return ok;
}

#if defined(__x86_64__) || defined(__aarch64__)
// With the module, the library's writable segment is all resident once loaded, .bss included, which no
// relocation and no code has written; without it, none of that area is.
TEST(PrefaultAudit, PopulatesALibrarysWritableSegmentsAsTheLoaderMapsIt) {
  ASSERT_TRUE(fs::exists(kModule)) << kModule;
  const auto [without, pages] = ProbeResident(nullptr);
  EXPECT_EQ(pages, 256);
  EXPECT_EQ(without, 0);
  const auto [with, pages_with] = ProbeResident(kModule.c_str());
  EXPECT_EQ(pages_with, 256);
  EXPECT_EQ(with, KernelPopulates() ? 256 : 0);
  // An empty LD_AUDIT loads nothing: the way to turn it off (PrefaultLibrariesInChildren leaves it so).
  EXPECT_EQ(ProbeResident("").first, 0);
}
#endif

// In a child of its own (the test's environment stays untouched): the function's answer and the
// LD_AUDIT that the processes it starts then see.
struct Seen {
  std::string returned;
  std::string env;
};
Seen InChild(const char* before) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    const test::ScopedEnv ld_audit("LD_AUDIT", before);  // the child's only: it ends with _Exit
    const std::string r = PrefaultLibrariesInChildren();
    std::string seen;
    RunCaptured("env", {"/bin/sh", "-c", "printf %s \"${LD_AUDIT-unset}\""}, &seen);
    const std::string msg = r + '\n' + seen;
    const ssize_t w = ::write(fds[1], msg.data(), msg.size());
    std::_Exit(w == static_cast<ssize_t>(msg.size()) ? 0 : 1);
  }
  ::close(fds[1]);
  std::string msg;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  int st = 0;
  ::waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  const size_t nl = msg.find('\n');
  if (nl == std::string::npos) return {};
  return {msg.substr(0, nl), msg.substr(nl + 1)};
}

TEST(PrefaultLibrariesInChildren, NamesTheModuleBesideTheBinaryUnlessLdAuditIsSet) {
#if defined(__x86_64__) || defined(__aarch64__)
  const Seen fresh = InChild(nullptr);
  ASSERT_FALSE(fresh.returned.empty());
  EXPECT_TRUE(fs::equivalent(fresh.returned, kModule)) << fresh.returned;  // <bin>/../libexec/mrvs
  EXPECT_EQ(fresh.env, fresh.returned);
#endif
  const Seen users = InChild("/some/audit.so");
  EXPECT_EQ(users.returned, "");
  EXPECT_EQ(users.env, "/some/audit.so");
  const Seen off = InChild("");
  EXPECT_EQ(off.returned, "");
  EXPECT_EQ(off.env, "");
}

}  // namespace
}  // namespace mrvs
