#include "mrvs/common/process.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/test/test_util.h"

namespace mrvs {
namespace {

using ::testing::HasSubstr;

const std::atomic<bool> kNever{false};

TEST(Supervisor, KeepsTheExitAndTheLastStderrLineWithoutTheNamePrefix) {
  Supervisor s;
  ChildProcess& c =
      s.Start("tool", {"/bin/sh", "-c", "echo first >&2; echo 'tool: error: the reason' >&2; exit 3"}, "", false);
  s.WaitAll({&c}, 5.0, kNever, nullptr);
  EXPECT_TRUE(c.done);
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.exit_code, 3);
  EXPECT_EQ(c.status(), 3);
  EXPECT_EQ(c.HowEnded(), "exit 3");
  EXPECT_EQ(c.last_line, "the reason");
}

TEST(Supervisor, ReportsTheSignalThatEndedAChild) {
  Supervisor s;
  ChildProcess& c = s.Start("victim", {"/bin/sh", "-c", "kill -KILL $$"}, "", false);
  s.WaitAll({&c}, 5.0, kNever, nullptr);
  EXPECT_EQ(c.signal, SIGKILL);
  EXPECT_EQ(c.status(), 128 + SIGKILL);
  EXPECT_EQ(c.HowEnded(), "killed by SIGKILL");
}

TEST(Supervisor, PollWakesWhenAChildEndsThoughAProcessItStartedKeepsItsStderrOpen) {
  // The child leaves a process behind that holds the child's stderr pipe: the pipe never closes, so only the
  // end of the child itself can wake the wait. Without that, Poll would return at its 60 s timeout.
  Supervisor s;
  ChildProcess& c = s.Start("parent", {"/bin/sh", "-c", "sleep 30 & echo bye >&2; exit 4"}, "", false);
  const auto t0 = std::chrono::steady_clock::now();
  while (!c.done) s.Poll(60000);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::kill(-c.pid, SIGKILL);  // the sleep, in the child's process group
  EXPECT_EQ(c.exit_code, 4);
  EXPECT_EQ(c.last_line, "bye");
  EXPECT_LT(waited, 20.0) << "Poll slept to its timeout instead of waking at the child's end";
}

TEST(Supervisor, GivesTheOthersTheGraceThenEndsThemWhenOneFails) {
  Supervisor s;
  ChildProcess& bad = s.Start("bad", {"/bin/sh", "-c", "exit 1"}, "", false);
  ChildProcess& slow = s.Start("slow", {"/bin/sleep", "60"}, "", false);
  s.WaitAll({&bad, &slow}, 0.2, kNever, nullptr);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(slow.signal, SIGTERM);
  EXPECT_LT(bad.end_order, slow.end_order);
}

TEST(Supervisor, ForwardsAStopToEveryChild) {
  Supervisor s;
  ChildProcess& a = s.Start("a", {"/bin/sleep", "60"}, "", false);
  const std::atomic<bool> stop{true};
  s.WaitAll({&a}, 5.0, stop, [] { return SIGINT; });
  EXPECT_EQ(a.signal, SIGINT);
}

TEST(Supervisor, MeasuresTheCpuTimeOfAChild) {
  Supervisor s;
  ChildProcess& c = s.Start("busy", {"/bin/sh", "-c", "i=0; while [ $i -lt 300000 ]; do i=$((i+1)); done"}, "", false);
  s.WaitAll({&c}, 5.0, kNever, nullptr);
  ASSERT_TRUE(c.ok());
  EXPECT_GT(c.cpu_sec, 0.01);  // 300000 shell iterations take well over 10 ms of CPU
  EXPECT_GT(c.max_rss_kb, 0);
}

TEST(Supervisor, RefusesAProgramThatCannotStart) {
  Supervisor s;
  try {
    s.Start("ghost", {"/nonexistent/ghost"});
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot start ghost (/nonexistent/ghost)"));
  }
}

TEST(Supervisor, FeedsAChildsStdinAndClosesIt) {
  Supervisor s;
  // The child reads one line, says it on stderr, and ends at the end of its input.
  ChildProcess& c =
      s.Start("reader", {"/bin/sh", "-c", "read line; echo \"got $line\" >&2; cat >/dev/null; exit 0"}, "",
              /*forward_stderr=*/false, /*stdin_pipe=*/true);
  ASSERT_GE(c.stdin_fd, 0);
  EXPECT_TRUE(s.WriteStdin(c, "go\n"));
  s.CloseStdin(c);
  EXPECT_EQ(c.stdin_fd, -1);
  s.WaitAll({&c}, 5.0, kNever, nullptr);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.last_line, "got go");
}

TEST(Supervisor, WritingToAChildThatHasEndedFailsWithoutEndingThisProcess) {
  Supervisor s;
  ChildProcess& c = s.Start("gone", {"/bin/sh", "-c", "exit 0"}, "", false, /*stdin_pipe=*/true);
  s.WaitAll({&c}, 5.0, kNever, nullptr);
  // The pipe's reader is gone: EPIPE, and no SIGPIPE reaches this process (it would end the test).
  EXPECT_FALSE(s.WriteStdin(c, std::string(1 << 17, 'x')));
  EXPECT_FALSE(s.WriteStdin(c, "again\n"));
  s.CloseStdin(c);
  EXPECT_FALSE(s.WriteStdin(c, "closed\n"));
}

// A descriptor handed to a child (mrvs_run's --loop-fd socket): the child finds it as kPassedFd and what it
// writes there arrives here; the one it inherits is its only other copy, so its end is the end of file.
TEST(Supervisor, HandsADescriptorToAChildAsFdThree) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv), 0);
  Supervisor s;
  const std::string script = "printf L >&" + std::to_string(kPassedFd) + "; sleep 0.2";
  ChildProcess& c = s.Start("writer", {"/bin/sh", "-c", script}, "", false, false, /*pass_fd=*/sv[1]);
  ::close(sv[1]);
  char buf[4] = {};
  ASSERT_EQ(::recv(sv[0], buf, sizeof buf, 0), 1);
  EXPECT_EQ(buf[0], 'L');
  EXPECT_EQ(::recv(sv[0], buf, sizeof buf, 0), 0);  // the child has ended: its copy is closed
  s.WaitAll({&c}, 5.0, kNever, nullptr);
  EXPECT_TRUE(c.ok());
  ::close(sv[0]);
}

// on_end comes once for each child as it is found ended, with its exit, while the others run on.
TEST(Supervisor, WaitAllSaysWhenEachChildEnds) {
  Supervisor s;
  ChildProcess& quick = s.Start("quick", {"/bin/sh", "-c", "exit 3"}, "", false);
  ChildProcess& slow = s.Start("slow", {"/bin/sh", "-c", "sleep 0.5"}, "", false);
  std::vector<std::string> ended;
  bool slow_ran_on = false;
  s.WaitAll({&quick, &slow}, 5.0, kNever, nullptr, [&](ChildProcess& c) {
    ended.push_back(c.name);
    if (&c == &quick) {
      EXPECT_EQ(c.exit_code, 3);
      slow_ran_on = !slow.done;
    }
  });
  EXPECT_EQ(ended, (std::vector<std::string>{"quick", "slow"}));
  EXPECT_TRUE(slow_ran_on);
  EXPECT_TRUE(slow.ok());
}

TEST(RunCaptured, ReturnsStdoutAndTheExit) {
  std::string out;
  const ChildProcess c = RunCaptured("echo", {"/bin/sh", "-c", "printf 'a\\nb'; echo oops >&2; exit 2"}, &out);
  EXPECT_EQ(out, "a\nb");
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_EQ(c.last_line, "oops");
}

// The processes started afterwards get glibc's huge-page tunable, unless GLIBC_TUNABLES was set: then
// theirs stays as it was. (In a child of its own: the test's environment stays untouched.)
TEST(PreferHugePagesInChildren, SetsTheTunableUnlessOneIsSet) {
  auto child_sees = [](const char* before) {
    std::string out;
    const pid_t pid = ::fork();
    if (pid == 0) {
      const test::ScopedEnv tunables("GLIBC_TUNABLES", before);  // the child's only: it ends with _Exit
      PreferHugePagesInChildren();
      std::string seen;
      RunCaptured("env", {"/bin/sh", "-c", "printf %s \"$GLIBC_TUNABLES\""}, &seen);
      std::_Exit(seen == (before ? before : "glibc.malloc.hugetlb=1") ? 0 : 1);
    }
    int st = 0;
    ::waitpid(pid, &st, 0);
    return WIFEXITED(st) && WEXITSTATUS(st) == 0;
  };
  EXPECT_TRUE(child_sees(nullptr));
  EXPECT_TRUE(child_sees("glibc.malloc.arena_max=2"));
}

}  // namespace
}  // namespace mrvs
