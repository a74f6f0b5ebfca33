// The local pool of mrvs_sweep run (local_pool.h): the camera workers of its slots and the points' run-point
// children.
#include "local_pool.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/process.h"
#include "mrvs/experiment/sweep_plan.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::apps::sweep {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using summary::SweepFile;

std::string Duration(double sec) {
  if (!std::isfinite(sec) || sec < 0) return "--:--";
  const long s = std::lround(sec);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  return fmt::format("{:02}:{:02}", s / 60, s % 60);
}

// The local pool's camera workers: one per slot, up for all of the slot's points. Each point's run is told
// its run id (mrvs_run --camera attached --run-id), the worker is told the same id with the point's
// scenario and folder on its standard input. A worker that ends is started again for the slot's next point
// (the point it served fails by its controller's timeout).
class CameraWorkers {
 public:
  CameraWorkers(Supervisor& procs, std::string dir, std::string url, int slots)
      : procs_(procs),
        dir_(std::move(dir)),
        url_(std::move(url)),
        workers_(static_cast<size_t>(slots), nullptr),
        starts_(static_cast<size_t>(slots), 0) {
    std::error_code ec;  // the workers' logs of this run of the pool (an earlier run's go)
    fs::remove_all(summary::InSweep(dir_, SweepFile::kCameraWorkers), ec);
    fs::create_directories(summary::InSweep(dir_, SweepFile::kCameraWorkers), ec);
  }

  /// Tells the slot's worker (started now if it has none, or replaced if it has ended) to serve `run_id`.
  void Serve(int slot, const std::string& run_id, const std::string& point_dir) {
    const std::string request = "serve\t" + run_id + "\t" + summary::InPoint(point_dir, summary::PointFile::kScenario) +
                                "\t" + point_dir + "\n";
    if (procs_.WriteStdin(WorkerFor(slot), request)) return;
    // Its pipe is closed: it has ended, or is ending, unreaped yet. Replaced now.
    ChildProcess*& w = workers_[static_cast<size_t>(slot)];
    fmt::print(stderr, "mrvs_sweep: the camera worker of slot {} takes no request ({}); starting another\n", slot,
               w->HowEnded());
    std::fflush(stderr);
    procs_.Signal(*w, SIGKILL);
    w = nullptr;
    if (!procs_.WriteStdin(WorkerFor(slot), request))
      throw RunError(fmt::format("the camera worker of slot {} takes no request", slot));
  }

  void Signal(int sig) {
    for (ChildProcess* w : workers_)
      if (w) procs_.Signal(*w, sig);
  }

  /// The workers read end of file and exit; one that does not within a second is stopped.
  void End() {
    for (ChildProcess* w : workers_)
      if (w) procs_.CloseStdin(*w);
    for (int k = 0; k < 50 && std::any_of(workers_.begin(), workers_.end(), [](auto* w) { return w && !w->done; }); ++k)
      procs_.Poll(20);
    Signal(SIGTERM);
  }

 private:
  ChildProcess& WorkerFor(int slot) {
    ChildProcess*& w = workers_[static_cast<size_t>(slot)];
    if (w && !w->done) return *w;
    if (w) {
      fmt::print(stderr, "mrvs_sweep: the camera worker of slot {} {}{}; starting another\n", slot, w->HowEnded(),
                 w->last_line.empty() ? "" : ": " + w->last_line);
      std::fflush(stderr);
    }
    std::vector<std::string> cmd = {SelfDir() + "/mrvs_camera", "worker"};
    if (!url_.empty()) cmd.insert(cmd.end(), {"--lcm-url", url_});
    // Its log: slotK.log, then slotK-2.log for the slot's second worker, ... (each keeps what it served).
    const int n = ++starts_[static_cast<size_t>(slot)];
    w = &procs_.Start(fmt::format("camera worker {}", slot), cmd,
                      n == 1 ? summary::InSweep(dir_, SweepFile::kWorkerLog, {{"slot", std::to_string(slot)}})
                             : summary::InSweep(dir_, SweepFile::kLaterWorkerLog,
                                                {{"slot", std::to_string(slot)}, {"start", std::to_string(n)}}),
                      /*forward_stderr=*/false, /*stdin_pipe=*/true);
    return *w;
  }

  Supervisor& procs_;
  std::string dir_, url_;
  std::vector<ChildProcess*> workers_;
  std::vector<int> starts_;
};

// The points of a planned sweep run locally, `jobs` at once, each a run-point child.
class LocalPool {
 public:
  LocalPool(const Plan& plan, int jobs, bool force, bool warm, std::string url)
      : plan_(plan), jobs_(jobs), force_(force), url_(std::move(url)), tty_(::isatty(STDOUT_FILENO)) {
    for (size_t i = 0; i < plan.size(); ++i)
      if (force || !plan.Done(i)) todo_.push_back(i);
    skipped_ = plan.size() - todo_.size();
    slot_busy_.assign(static_cast<size_t>(jobs), false);
    procs_.ChildrenDieWithThis();  // no point or camera worker outlives the sweep
    if (warm) workers_.emplace(procs_, plan.dir, url_, jobs);
  }

  /// Runs every point to do; returns the pool's exit code (130 when stopped), collect included.
  int Run();

 private:
  struct Running {
    ChildProcess* point;
    size_t index;
    int slot;
  };
  void StartNext();
  void Reap();
  void Progress(bool final) const;

  const Plan& plan_;
  const int jobs_;
  const bool force_;
  const std::string url_;
  const bool tty_;
  std::vector<size_t> todo_;
  size_t skipped_ = 0, next_ = 0, finished_ = 0, failed_ = 0;
  std::vector<std::string> failures_;
  std::vector<Running> running_;
  std::vector<bool> slot_busy_;
  Clock::time_point t0_ = Clock::now();
  Supervisor procs_;
  std::optional<CameraWorkers> workers_;  // declared after procs_: goes first
};

void LocalPool::Progress(bool final) const {
  if (!tty_) return;
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
  const double eta = finished_ > 0 ? elapsed / finished_ * (todo_.size() - finished_) : std::nan("");
  fmt::print("\r\033[Kmrvs_sweep: {}/{} done, {} failed, {} running, {} elapsed, ETA {}", finished_ + skipped_,
             plan_.size(), failed_, running_.size(), Duration(elapsed), Duration(eta));
  if (final) fmt::print("\n");
  std::fflush(stdout);
}

void LocalPool::StartNext() {
  const size_t i = todo_[next_++];
  const int slot = static_cast<int>(std::find(slot_busy_.begin(), slot_busy_.end(), false) - slot_busy_.begin());
  std::vector<std::string> cmd = {SelfDir() + "/mrvs_sweep", "run-point", plan_.dir, std::to_string(i)};
  if (force_) cmd.push_back("--force");
  if (workers_) {
    const std::string run_id = messaging::NewRunId();
    workers_->Serve(slot, run_id, plan_.PointDir(i));
    cmd.insert(cmd.end(), {"--camera-run-id", run_id});
  }
  slot_busy_[static_cast<size_t>(slot)] = true;
  running_.push_back({&procs_.Start(plan_.Name(i), cmd, "", /*forward_stderr=*/false), i, slot});
}

// Each point that has ended: counted (an interrupted one is not: it runs again next time), reported.
void LocalPool::Reap() {
  for (auto it = running_.begin(); it != running_.end();) {
    ChildProcess* c = it->point;
    if (!c->done) {
      ++it;
      continue;
    }
    const size_t i = it->index;
    slot_busy_[static_cast<size_t>(it->slot)] = false;
    const std::string name = plan_.Name(i);
    const std::optional<experiment::PointStatus> st = experiment::ReadPointStatus(plan_.PointDir(i));
    if (!st || st->status != experiment::PointState::kInterrupted) {
      ++finished_;
      std::string error;
      if (!c->ok()) {
        ++failed_;
        error = st ? st->error : c->last_line;
        if (error.empty()) error = "run-point " + c->HowEnded();
        failures_.push_back(name + ": " + error + " (" + summary::InPoint(plan_.PointDir(i), summary::PointFile::kLog) +
                            ")");
      }
      if (!tty_) {
        const double wall = st ? st->wall_sec : 0.0;
        fmt::print("mrvs_sweep: [{}/{}] {} {} in {:.1f} s{}\n", finished_ + skipped_, plan_.size(), name,
                   c->ok() ? "done" : "FAILED", wall, error.empty() ? "" : ": " + error);
        std::fflush(stdout);
      }
    }
    it = running_.erase(it);
  }
}

int LocalPool::Run() {
  fmt::print("mrvs_sweep: {} points in {}, {} at once{}\n", plan_.size(), plan_.dir, jobs_,
             skipped_ ? fmt::format(", {} already done (--force reruns them)", skipped_) : "");
  std::fflush(stdout);
  t0_ = Clock::now();
  while ((next_ < todo_.size() && !Stopped()) || !running_.empty()) {
    while (!Stopped() && next_ < todo_.size() && running_.size() < static_cast<size_t>(jobs_)) StartNext();
    Progress(false);
    procs_.Poll(200);
    if (Stopped()) {
      for (auto& r : running_) procs_.Signal(*r.point, SIGINT);
      if (workers_) workers_->Signal(SIGINT);
    }
    Reap();
  }
  Progress(true);
  if (workers_) workers_->End();
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
  if (Stopped()) {
    fmt::print("mrvs_sweep: stopped ({}) after {}: {} of {} points done; run the same command to go on\n",
               StopSignal() == SIGTERM ? "SIGTERM" : "SIGINT", Duration(elapsed), finished_ + skipped_ - failed_,
               plan_.size());
    std::fflush(stdout);
    Collect(plan_.dir, /*quiet=*/true);
    return 130;
  }
  fmt::print("mrvs_sweep: {} points run in {} ({} failed)\n", todo_.size(), Duration(elapsed), failed_);
  std::fflush(stdout);
  // The pool's own time (without the plan and collect), for bench/sweep.sh.
  experiment::SweepPlan planned = plan_.doc;
  planned.last_run =
      experiment::PoolRun{jobs_, static_cast<int64_t>(todo_.size()), static_cast<int64_t>(failed_), elapsed};
  planned.Write(summary::InSweep(plan_.dir, SweepFile::kPlan));
  const int rc = Collect(plan_.dir, false);
  return failed_ > 0 || rc != 0 ? 1 : 0;
}

}  // namespace

int RunLocalPool(const Plan& plan, int jobs, bool force, bool warm, const std::string& url) {
  return LocalPool(plan, jobs, force, warm, url).Run();
}

}  // namespace mrvs::apps::sweep
