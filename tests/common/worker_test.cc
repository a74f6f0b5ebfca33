// Worker: jobs run in the order handed over, one at a time, at most `depth` waiting; the first failure
// reaches the next Submit and Close; Close waits for every job.
#include "mrvs/common/worker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace mrvs {
namespace {

using ::testing::HasSubstr;

TEST(Worker, RunsEveryJobInOrderBeforeCloseReturns) {
  std::vector<int> seen;  // written by the worker's thread only, read after Close
  Worker<int> w(3, [&](int& job) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    seen.push_back(job);
  });
  for (int i = 0; i < 50; ++i) w.Submit(i);
  EXPECT_EQ(w.Close(), "");
  ASSERT_EQ(seen.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(seen[static_cast<size_t>(i)], i);
  EXPECT_EQ(w.Close(), "") << "a second Close";
}

TEST(Worker, AtMostDepthJobsWaitOrRun) {
  std::atomic<bool> release{false};
  std::atomic<int> started{0};
  Worker<int> w(2, [&](int&) {
    ++started;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  w.Submit(1);  // runs, and blocks
  w.Submit(2);  // waits: 2 in the queue
  std::atomic<bool> third_in{false};
  std::thread t([&] {
    w.Submit(3);  // must wait for room
    third_in = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(third_in) << "a third job was taken while two were waiting or running";
  release = true;
  t.join();
  EXPECT_TRUE(third_in);
  EXPECT_EQ(w.Close(), "");
  EXPECT_EQ(started, 3);
}

TEST(Worker, TheFirstFailureStopsItAndReachesTheLoop) {
  std::vector<int> seen;
  Worker<int> w(4, [&](int& job) {
    if (job == 3) throw std::runtime_error("disk full at job 3");
    if (job == 5) throw std::runtime_error("a later failure");
    seen.push_back(job);
  });
  std::string error;
  try {
    for (int i = 0; i < 1000; ++i) w.Submit(i);
  } catch (const RunError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "disk full at job 3");
  EXPECT_THROW(w.Drain(), RunError);
  EXPECT_EQ(w.Close(), "disk full at job 3");
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2})) << "no job runs after a failure";
}

TEST(Worker, DrainWaitsForEveryJob) {
  std::atomic<int> done{0};
  Worker<int> w(8, [&](int&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ++done;
  });
  for (int i = 0; i < 6; ++i) w.Submit(i);
  w.Drain();
  EXPECT_EQ(done, 6);
  EXPECT_EQ(w.Close(), "");
}

TEST(Worker, GivesBackJobsThatRanForTheirBuffers) {
  Worker<std::vector<int>> w(2, [](std::vector<int>& job) { job.clear(); });
  std::vector<int> a(1000, 7);
  const int* storage = a.data();
  w.Submit(std::move(a));
  w.Drain();
  const std::vector<int> back = w.Recycled();
  EXPECT_TRUE(back.empty());
  EXPECT_GE(back.capacity(), 1000u);
  EXPECT_EQ(back.data(), storage) << "the same buffer";
  EXPECT_TRUE(w.Recycled().empty()) << "none left: a new one";
  EXPECT_EQ(w.Close(), "");
}

}  // namespace
}  // namespace mrvs
