#pragma once
// The launcher of a run's processes (mrvs_run; mrvs_sweep run-point launches mrvs_run through it): starts
// them supervised (process.h), hears the controller's word on the loop socket, waits for them all with the
// grace periods below, says in one line how those that failed ended, and accounts for the CPU the whole
// command used.
//
// The loop socket: a socket pair whose far end the controller gets as its descriptor kPassedFd
// (mrvs_controller --loop-fd 3). It writes one byte at each point of the run that the launcher waits for:
//   'L'  the frame loop has begun (the launcher starts the page's process and the exact linear
//        counterpart then, so that they do not share the cores with the camera's start);
//   'F'  a complete run's files are written (errors.csv, frames.csv, summary.json): its figures can be
//        drawn while the camera finishes camera.mp4;
// and the socket's end when the controller ends (or closes it).
#include <sys/resource.h>

#include <atomic>
#include <mutex>
#include <string>
#include <vector>

#include "mrvs/common/process.h"

namespace mrvs {

/// How long each side of a run's end may take, and why.
namespace grace {
/// After one process of a run ended badly, or a stop was asked for: the others' time to notice and finish
/// on their own, on top of the run's peer timeout (pipeline.peer_timeout_sec, within which a process
/// notices that its peer is gone): encoding a video's last frames and writing the summary take well under
/// a second on a loaded machine.
constexpr double kFinishAfterPeerSec = 2.0;
/// From SIGTERM to SIGKILL (Supervisor::WaitAll): a process that handles SIGTERM finalises its files
/// (the videos' trailers) in well under this; one that is stuck gets killed.
constexpr double kTermToKillSec = 5.0;
/// mrvs_controller, after its STOP: how long it waits for the camera's DONE (the camera encodes
/// camera.mp4's last frames first, at most a few hundred milliseconds; a camera that never answers is
/// reported, and the run's own files are written already).
constexpr double kCameraDoneSec = 3.0;
/// mrvs_sweep run-point, after a stop reached it: how long its mrvs_run gets to end on its own, its own
/// processes' grace (the peer timeout and the above) included.
constexpr double kRunCommandSec = 60.0;
}  // namespace grace

/// The controller's words on the loop socket.
enum class LoopWord {
  kLoopBegun,     // 'L'
  kFilesWritten,  // 'F'
  kEnded,         // the socket's end (the controller ended), or a byte that is not a word
};

/// CPU seconds (user + system) of a getrusage record.
double CpuSec(const rusage& r);

/// What a command and the children it reaped have used since this object was made (getrusage: a shell
/// that ran a build and then exec'd the command hands its children's CPU time on, which is left out).
class CommandUsage {
 public:
  CommandUsage();
  /// This process's CPU seconds since then.
  double SelfCpuSec() const;
  /// This process's and every reaped descendant's CPU seconds since then.
  double TotalCpuSec() const;
  /// This process's peak resident set (KiB).
  long SelfMaxRssKb() const;

 private:
  rusage self0_{}, children0_{};
};

class RunLauncher {
 public:
  /// `with_loop_socket`: make the loop socket (the child started with `loop` gets its far end).
  explicit RunLauncher(bool with_loop_socket);
  ~RunLauncher();
  RunLauncher(const RunLauncher&) = delete;
  RunLauncher& operator=(const RunLauncher&) = delete;

  /// Starts a process of the run (Supervisor::Start: its stderr forwarded, its last line kept). `loop`: the
  /// one that speaks on the loop socket, at most one; it gets the far end as kPassedFd, and this process's
  /// copy is closed once it started (or failed to), so that the socket ends with it. RunError if it
  /// cannot start; then the far end is closed too, and NextWord says kEnded.
  ChildProcess& Start(const std::string& name, const std::vector<std::string>& argv, bool loop = false);

  /// Closes this process's copy of the far end without starting the loop process (a run that stops
  /// before it): NextWord says kEnded. Start does it itself.
  void AbandonLoop();

  /// Blocks until the loop process's next word; kEnded from then on once the socket has ended. kEnded
  /// at once without a loop socket. One caller at a time (the launcher's threads take turns).
  LoopWord NextWord();

  /// Waits for every process started here: when one ends badly, or `stop` is set (its signal forwarded,
  /// stop_signal() or SIGINT), the others get `grace_sec` to finish on their own, then SIGTERM, then
  /// SIGKILL grace::kTermToKillSec later.
  void Wait(double grace_sec, const std::atomic<bool>& stop, int (*stop_signal)());

  /// Whether every process started here ended well (exit 0).
  bool ok() const;
  /// How those that did not end well ended, in the order they ended, each with its last line on stderr:
  /// "mrvs_controller killed by SIGKILL; mrvs_camera exit 1: no capture request" ("" when ok()).
  std::string Failure() const;
  const std::vector<ChildProcess*>& processes() const { return processes_; }
  Supervisor& supervisor() { return procs_; }

 private:
  Supervisor procs_;
  std::vector<ChildProcess*> processes_;
  int near_fd_ = -1, far_fd_ = -1;  // the loop socket: this process's end, the loop process's end
  bool ended_ = false;              // the loop socket ended (NextWord said kEnded)
  std::mutex word_mutex_;
};

}  // namespace mrvs
