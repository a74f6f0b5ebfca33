#include "mrvs/pipeline/scheduling.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <thread>

#include "mrvs/common/error.h"
#include "mrvs/pipeline/scheduling.h"
#include "mrvs/test/test_util.h"

namespace mrvs::pipeline {
namespace {

using test::ScopedEnv;

struct Seen {
  std::string said;
  int policy = -1, priority = -1, child_policy = -1;
};

// On a thread of its own (the scheduling is the thread's): what it said, what the kernel says of the
// thread, and of a thread that it starts.
Seen EnterOnAThread() {
  Seen seen;
  std::thread t([&] {
    seen.said = EnterCriticalPathScheduling();
    seen.policy = sched_getscheduler(0);
    sched_param p{};
    sched_getparam(0, &p);
    seen.priority = p.sched_priority;
    std::thread child([&] { seen.child_policy = sched_getscheduler(0); });
    child.join();
  });
  t.join();
  return seen;
}

// CAP_SYS_NICE in the process's effective capabilities (/proc/self/status CapEff, bit 23).
bool HasCapSysNice() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("CapEff:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> 23) & 1;
  return false;
}

// Where the process may (root, CAP_SYS_NICE, an rtprio limit), the thread runs SCHED_FIFO at the
// critical path's priority and what it starts runs as an ordinary thread (reset on fork); where it may
// not, it stays an ordinary thread and says why.
TEST(CriticalPathScheduling, FifoWhereAllowedWithItsChildrenOrdinary) {
  ScopedEnv env("MRVS_LOOP_PRIORITY", nullptr);
  const Seen seen = EnterOnAThread();
  const int reset = SCHED_RESET_ON_FORK;
  if (seen.said.rfind("SCHED_FIFO", 0) == 0) {
    EXPECT_EQ(seen.said, "SCHED_FIFO priority " + std::to_string(kCriticalPathPriority));
    EXPECT_EQ(seen.policy & ~reset, SCHED_FIFO);
    EXPECT_NE(seen.policy & reset, 0);
    EXPECT_EQ(seen.priority, kCriticalPathPriority);
    EXPECT_EQ(seen.child_policy, SCHED_OTHER);
  } else {
    EXPECT_EQ(seen.said.rfind("SCHED_OTHER: SCHED_FIFO refused: ", 0), 0u) << seen.said;
    EXPECT_EQ(seen.policy, SCHED_OTHER);
    EXPECT_FALSE(HasCapSysNice()) << "a process with CAP_SYS_NICE was refused SCHED_FIFO: " << seen.said;
  }
}

TEST(CriticalPathScheduling, NormalInTheEnvironmentLeavesTheThreadAsItIs) {
  ScopedEnv env("MRVS_LOOP_PRIORITY", "normal");
  const Seen seen = EnterOnAThread();
  EXPECT_EQ(seen.said, "SCHED_OTHER: MRVS_LOOP_PRIORITY=normal");
  EXPECT_EQ(seen.policy, SCHED_OTHER);
  EXPECT_NO_THROW(CheckLoopPriorityEnvironment());
}

TEST(CriticalPathScheduling, AnyOtherValueIsAUserError) {
  ScopedEnv env("MRVS_LOOP_PRIORITY", "high");
  try {
    CheckLoopPriorityEnvironment();
    FAIL() << "no error";
  } catch (const UserError& e) {
    EXPECT_STREQ(e.what(), "MRVS_LOOP_PRIORITY=high: use fifo (the default) or normal");
  }
  env.Set("fifo");
  EXPECT_NO_THROW(CheckLoopPriorityEnvironment());
}

}  // namespace
}  // namespace mrvs::pipeline
