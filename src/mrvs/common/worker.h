#pragma once
// A thread of its own that runs jobs in the order they are handed over, so that work a loop does not wait
// for (drawing and encoding a video frame) runs beside it. At most `depth` jobs wait: a loop that runs
// ahead waits for the thread rather than queueing without bound. The first failure (an exception's text)
// stops the thread; the next Submit throws it as a RunError, and Close returns it. Jobs run one at a time,
// each after the one before, so their results are those of running them in line.
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "mrvs/common/error.h"

namespace mrvs {

template <class Job>
class Worker {
 public:
  /// Starts the thread; `run` is called there for each job.
  Worker(size_t depth, std::function<void(Job&)> run) : depth_(depth), run_(std::move(run)) {
    thread_ = std::thread([this] { Loop(); });
  }
  /// Close, if not called.
  ~Worker() { Close(); }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  /// Hands over a job; waits while `depth` jobs wait. RunError with the first failure of an earlier job.
  void Submit(Job job) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return queue_.size() < depth_ || !error_.empty(); });
    if (!error_.empty()) throw RunError(error_);
    queue_.push_back(std::move(job));
    changed_.notify_all();
  }
  /// A job that has run, for its buffers to be used again (a default one when none is left).
  Job Recycled() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (done_.empty()) return Job{};
    Job j = std::move(done_.back());
    done_.pop_back();
    return j;
  }
  /// Waits until every job handed over has run (or one failed); RunError with the first failure.
  void Drain() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return queue_.empty(); });
    if (!error_.empty()) throw RunError(error_);
  }
  /// Waits until every job handed over has run (or one failed), and stops the thread; the first failure
  /// ("" when none). Idempotent: later calls return "".
  std::string Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (closed_) return "";
      closed_ = true;
      changed_.notify_all();
    }
    thread_.join();
    return error_;
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      changed_.wait(lock, [&] { return !queue_.empty() || closed_; });
      if (queue_.empty()) return;  // closed, and every job has run
      Job job = std::move(queue_.front());
      lock.unlock();
      std::string failure;
      try {
        run_(job);
      } catch (const std::exception& e) {
        failure = e.what();
      }
      lock.lock();
      queue_.pop_front();  // only now: a full queue counts the job that runs
      if (done_.size() < depth_) done_.push_back(std::move(job));
      if (!failure.empty() && error_.empty()) error_ = failure;
      if (!error_.empty()) queue_.clear();  // nothing more after a failure
      changed_.notify_all();
    }
  }

  const size_t depth_;
  const std::function<void(Job&)> run_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;  // its front is the job running
  std::vector<Job> done_;
  bool closed_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace mrvs
