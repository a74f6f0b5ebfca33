#include "mrvs/common/launcher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/test/test_util.h"

namespace mrvs {
namespace {

using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

// The launcher's state machine, driven by processes that speak its protocol as mrvs_controller does
// (one byte on descriptor 3: 'L' as the loop begins, 'F' once the files are written) and end as a
// controller or a camera can: well, with an error line, by a signal, before or after a word.
std::vector<std::string> Sh(const std::string& script) { return {"/bin/sh", "-c", script}; }

const std::atomic<bool> kNoStop{false};

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

TEST(RunLauncher, HearsTheLoopsWordsThenItsEnd) {
  RunLauncher l(/*with_loop_socket=*/true);
  l.Start("controller", Sh("printf L >&3; sleep 0.05; printf F >&3; exit 0"), /*loop=*/true);
  EXPECT_EQ(l.NextWord(), LoopWord::kLoopBegun);
  EXPECT_EQ(l.NextWord(), LoopWord::kFilesWritten);
  EXPECT_EQ(l.NextWord(), LoopWord::kEnded);
  EXPECT_EQ(l.NextWord(), LoopWord::kEnded);  // and from then on
  l.Wait(1.0, kNoStop, nullptr);
  EXPECT_TRUE(l.ok());
  EXPECT_EQ(l.Failure(), "");
}

// A controller that dies before the loop began (the camera never READY, a bad file): the threads that
// wait for 'L' hear its end, and the failure names it with its last line.
TEST(RunLauncher, AProcessThatDiesBeforeItsFirstWordEndsTheWait) {
  RunLauncher l(true);
  l.Start("mrvs_controller", Sh("echo 'mrvs_controller: error: the camera was never READY' >&2; exit 1"), true);
  EXPECT_EQ(l.NextWord(), LoopWord::kEnded);
  l.Wait(1.0, kNoStop, nullptr);
  EXPECT_FALSE(l.ok());
  EXPECT_EQ(l.Failure(), "mrvs_controller exit 1: the camera was never READY");
}

// One fails in the loop: the other gets the grace to finish on its own, then SIGTERM; the failure lists
// them in the order they ended.
TEST(RunLauncher, OneFailingInTheLoopEndsTheOtherAfterTheGrace) {
  RunLauncher l(true);
  l.Start("mrvs_camera", Sh("exec sleep 30"));
  l.Start("mrvs_controller", Sh("printf L >&3; echo 'mrvs_controller: error: no answer' >&2; exit 1"), true);
  EXPECT_EQ(l.NextWord(), LoopWord::kLoopBegun);
  const auto t0 = Clock::now();
  l.Wait(/*grace_sec=*/0.3, kNoStop, nullptr);
  const double waited = Seconds(t0);
  EXPECT_GE(waited, 0.3);                          // the camera had its grace
  EXPECT_LT(waited, 0.3 + grace::kTermToKillSec);  // and SIGTERM ended it: no SIGKILL needed
  EXPECT_EQ(l.Failure(), "mrvs_controller exit 1: no answer; mrvs_camera killed by SIGTERM");
}

// A process that ignores SIGTERM is killed grace::kTermToKillSec after it.
TEST(RunLauncher, OneThatIgnoresSigtermIsKilled) {
  RunLauncher l(false);
  l.Start("stuck", Sh("trap '' TERM; while :; do sleep 0.05; done"));
  l.Start("failing", Sh("sleep 0.1; exit 2"));
  const auto t0 = Clock::now();
  l.Wait(0.1, kNoStop, nullptr);
  EXPECT_GE(Seconds(t0), 0.1 + grace::kTermToKillSec);
  EXPECT_EQ(l.Failure(), "failing exit 2; stuck killed by SIGKILL");
}

// After its files ('F'), a controller killed while it waits for the camera's DONE: both words were heard,
// then the end; its death is reported, the camera's clean end is not.
TEST(RunLauncher, ADeathAfterTheFilesIsStillAFailure) {
  RunLauncher l(true);
  l.Start("mrvs_camera", Sh("sleep 0.2; exit 0"));
  l.Start("mrvs_controller", Sh("printf LF >&3; kill -KILL $$"), true);
  EXPECT_EQ(l.NextWord(), LoopWord::kLoopBegun);
  EXPECT_EQ(l.NextWord(), LoopWord::kFilesWritten);
  EXPECT_EQ(l.NextWord(), LoopWord::kEnded);
  l.Wait(2.0, kNoStop, nullptr);
  EXPECT_EQ(l.Failure(), "mrvs_controller killed by SIGKILL");
}

// A stop (the user's Ctrl-C, SIGTERM) is forwarded to every process, which ends on its own.
TEST(RunLauncher, AStopIsForwardedToEveryProcess) {
  RunLauncher l(true);
  l.Start("mrvs_camera", Sh("trap 'exit 0' INT; while :; do sleep 0.02; done"));
  l.Start("mrvs_controller", Sh("trap 'exit 130' INT; printf L >&3; while :; do sleep 0.02; done"), true);
  EXPECT_EQ(l.NextWord(), LoopWord::kLoopBegun);
  std::atomic<bool> stop{false};
  std::thread user([&stop] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop.store(true);
  });
  l.Wait(3.0, stop, [] { return static_cast<int>(SIGINT); });
  user.join();
  EXPECT_EQ(l.Failure(), "mrvs_controller exit 130");
  EXPECT_EQ(l.NextWord(), LoopWord::kEnded);
}

// A byte that is not a word ends the listening (nothing more is waited for); no loop socket: kEnded.
TEST(RunLauncher, AnythingElseIsTheEnd) {
  RunLauncher l(true);
  l.Start("mrvs_controller", Sh("printf X >&3; sleep 0.05; printf L >&3"), true);
  EXPECT_EQ(l.NextWord(), LoopWord::kEnded);
  EXPECT_EQ(l.NextWord(), LoopWord::kEnded);
  l.Wait(1.0, kNoStop, nullptr);
  RunLauncher none(false);
  EXPECT_EQ(none.NextWord(), LoopWord::kEnded);
}

// A loop process that cannot start, or a run abandoned before it: a thread waiting for a word is not
// left waiting.
TEST(RunLauncher, AStartThatFailsOrAnAbandonedLoopEndsTheWait) {
  RunLauncher l(true);
  std::thread waiting([&l] { EXPECT_EQ(l.NextWord(), LoopWord::kEnded); });
  EXPECT_THAT(test::ErrorOf<RunError>([&] { l.Start("mrvs_controller", {"/nonexistent/mrvs_controller"}, true); }),
              HasSubstr("mrvs_controller"));
  waiting.join();

  RunLauncher abandoned(true);
  std::thread waiting2([&abandoned] { EXPECT_EQ(abandoned.NextWord(), LoopWord::kEnded); });
  abandoned.AbandonLoop();
  waiting2.join();
}

// The command's CPU: this process's own and, once reaped, its children's.
TEST(CommandUsage, CountsThisProcessAndTheChildrenItReaped) {
  const CommandUsage usage;
  {
    RunLauncher l(false);
    l.Start("busy", Sh("i=0; while [ $i -lt 200000 ]; do i=$((i+1)); done"));
    l.Wait(1.0, kNoStop, nullptr);
    ASSERT_TRUE(l.ok());
    const double child = l.processes()[0]->cpu_sec;
    EXPECT_GT(child, 0.01);
    // Its CPU is in the total (RUSAGE_CHILDREN has it once it is reaped), beside this process's own.
    EXPECT_GE(usage.TotalCpuSec(), child + usage.SelfCpuSec() - 1e-3);  // 1 ms: the rounding of two records
  }
  EXPECT_GT(usage.SelfMaxRssKb(), 0);
}

}  // namespace
}  // namespace mrvs
