#pragma once
// One command at a time in an output folder. Two runs (or two sweeps) writing into one folder cross each
// other's files: rows torn, a point "done" whose files the other removed. A FolderLock is an flock(2) on
// the folder itself: no file in it, and the kernel lets go of it when the last process that holds it ends,
// however it ends (SIGKILL included). The processes a holder starts inherit it (the descriptor is not
// close-on-exec), so a folder stays in use while any process of its run still writes there, even one whose
// launcher was killed.
#include <string>

namespace mrvs {

class FolderLock {
 public:
  /// Takes the folder `dir` (which exists) for this process, or throws UserError "DIR is in use by WHO
  /// (pid N); wait for it to end or give another --out", WHO the holder's command line (or that it has
  /// ended and the processes it started still hold the folder). RunError if the folder cannot be opened.
  static FolderLock Take(const std::string& dir);

  FolderLock(FolderLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  /// Closes this process's descriptor: the folder is free once no child holds it either.
  ~FolderLock();

 private:
  explicit FolderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

/// Who holds the flock of the file or folder `path` now, in words ("mrvs_run --config c.yaml --out d (pid
/// 12, on this host)"), from /proc/locks; "another process" when it cannot be told.
std::string LockHolder(const std::string& path);

}  // namespace mrvs
