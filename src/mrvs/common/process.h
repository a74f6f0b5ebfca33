#pragma once
// Child processes started with an argument vector (posix_spawn: no shell, no quoting) and supervised
// together: each child's stderr passes through a pipe, is forwarded line by line to this process's
// stderr, and its last line is kept, so that a failure can be reported as "who, how and why" in one line.
#include <sys/types.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace mrvs {

/// The descriptor number a child started with Start's `pass_fd` finds it under.
constexpr int kPassedFd = 3;

struct ChildProcess {
  std::string name;
  pid_t pid = -1;
  bool done = false;
  int exit_code = -1;     // when it exited
  int signal = 0;         // when a signal ended it
  std::string last_line;  // its last non-empty line on stderr, without the "name: error: " prefix
  int end_order = 0;      // 1 for the first child of its Supervisor to end, 2 for the next, ...
  // Its resources when it ended (wait4): user + system CPU seconds of it and the descendants it waited
  // for, and the largest resident set among them.
  double cpu_sec = 0.0;
  long max_rss_kb = 0;

  bool ok() const { return done && signal == 0 && exit_code == 0; }
  /// "exit 1" / "killed by SIGKILL" / "running".
  std::string HowEnded() const;
  /// The shell's convention: the exit code, or 128 + the signal.
  int status() const { return signal ? 128 + signal : exit_code; }

  int stderr_fd = -1;
  int stdin_fd = -1;  // the write end of its stdin, when started with one (Start's stdin_pipe)
  int pid_fd = -1;    // readable when it ends (pidfd_open), so that a wait wakes at once, not at its timeout
  bool forward = true;
  std::string partial;  // stderr read so far after its last newline
};

/// The environment variable through which a Supervisor whose children die with it (ChildrenDieWithThis)
/// tells each child its launcher's pid.
inline constexpr const char* kLauncherPidVar = "MRVS_LAUNCHER_PID";

/// In a process that a launcher started with ChildrenDieWithThis (kLauncherPidVar set): the kernel sends
/// it SIGTERM when the launcher ends, however it ends, SIGKILL included (PR_SET_PDEATHSIG; it follows the
/// launcher's thread that started it, which for every launcher of the project is its main thread), so that
/// no process of a run goes on writing into its folder without it; and SIGTERM at once if the launcher has
/// ended already. The variable is removed then, so that what this process starts does not take it for its
/// own. cli::RunGuarded calls it first, in every app.
void DieWithLauncher();

class Supervisor {
 public:
  Supervisor() = default;
  ~Supervisor();  // kills what still runs
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Starts argv[0] (an absolute path) with `argv`, in a process group of its own (a terminal's Ctrl-C
  /// reaches only this process, which forwards it). stdout goes to `stdout_path` (truncated) if given,
  /// else to this process's stdout; stderr is piped through this process (and forwarded to its stderr
  /// unless `forward_stderr` is false; its last line is kept either way). With `stdin_pipe`, its stdin is
  /// a pipe whose write end is `stdin_fd` (close it with CloseStdin). With `pass_fd` >= 0, the child gets
  /// that descriptor as its kPassedFd (this process keeps its own). RunError if it cannot start.
  ChildProcess& Start(const std::string& name, const std::vector<std::string>& argv,
                      const std::string& stdout_path = "", bool forward_stderr = true, bool stdin_pipe = false,
                      int pass_fd = -1);
  /// Writes `text` to a child's stdin pipe; false when the child has closed it (it has ended).
  bool WriteStdin(ChildProcess& c, const std::string& text);
  /// Closes a child's stdin pipe (it reads end of file).
  void CloseStdin(ChildProcess& c);

  /// Waits for `children` (all started here). When one fails, or `stop` is set (the signal that
  /// `stop_signal()` names is then forwarded; SIGINT if it names none), the others get `grace_sec` to notice and finish
  /// on their own (they finalise their files), then SIGTERM, then 5 s later SIGKILL. `on_end`, if given, is
  /// called once for each of them as it is found ended (done, with its exit), while the others may run on.
  void WaitAll(const std::vector<ChildProcess*>& children, double grace_sec, const std::atomic<bool>& stop,
               int (*stop_signal)(), const std::function<void(ChildProcess&)>& on_end = nullptr);
  /// Waits up to `timeout_ms` for output or an end (forwarding stderr meanwhile), then marks every child
  /// that has ended as done: a pool of children polls this and looks at `done`.
  void Poll(int timeout_ms);
  /// Sends `sig` to a child that still runs.
  void Signal(ChildProcess& c, int sig);

  /// The children started from now on end when this process ends (DieWithLauncher, which the project's
  /// apps call; the variable tells them). Start them from a thread that outlives them.
  void ChildrenDieWithThis() { die_with_this_ = true; }

 private:
  void Pump(int timeout_ms);
  void ReadStderr(ChildProcess& c);  // forwards and keeps what its pipe holds now
  bool Reap(ChildProcess& c, bool block);

  std::vector<std::unique_ptr<ChildProcess>> children_;
  int ended_ = 0;
  bool die_with_this_ = false;
};

/// Runs argv (no shell) to its end with stdout and stderr captured; returns the child with its exit and
/// last stderr line, and stdout's text in *out if given. RunError if it cannot start.
ChildProcess RunCaptured(const std::string& name, const std::vector<std::string>& argv, std::string* out = nullptr);

/// "SIGKILL", "SIGTERM", ... ("signal N" for others).
std::string SignalName(int sig);

/// For the processes a launcher starts from now on (mrvs_run, mrvs_sweep): glibc's malloc on transparent
/// huge pages (GLIBC_TUNABLES=glibc.malloc.hugetlb=1: glibc 2.35 and later; ignored by an older glibc and
/// where the kernel has them off), unless GLIBC_TUNABLES is set already. A fresh 4 KiB page of heap costs
/// a page fault, and a camera's start touches thousands (Mesa's shader compiler, the renderer's and the
/// encoder's buffers): docs/PERFORMANCE.md "Start-up of each process".
void PreferHugePagesInChildren();

/// For the processes a launcher starts from now on: LD_AUDIT names the project's rtld-audit module
/// (<bin>/../libexec/mrvs/mrvs_prefault.so, prefault_audit.cc), which populates each shared library's
/// writable segments in one system call as the loader maps it, before its relocations write them a page
/// fault at a time (the camera's libLLVM: 9.3 MB). Left alone where LD_AUDIT is set already (an empty one
/// turns it off), where the module is not there, or where its path holds a colon (LD_AUDIT's separator).
/// Returns the module's path, or "" where it is not used.
std::string PrefaultLibrariesInChildren();

}  // namespace mrvs
