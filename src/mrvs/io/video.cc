#include "mrvs/io/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"

namespace mrvs::io {

namespace {

std::string Ffmpeg() {
  const char* env = std::getenv("MRVS_FFMPEG");
  return env && *env ? env : "/usr/bin/ffmpeg";
}

bool WriteAll(int fd, const void* data, size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<size_t>(n);
  }
  return true;
}

std::string ReadAll(int fd) {
  std::string text;
  if (::lseek(fd, 0, SEEK_SET) != 0) return text;
  char buf[4096];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return text;
    text.append(buf, static_cast<size_t>(n));
  }
}

// ffmpeg's reason for a failure, from its messages: it ends with "CONTEXT: REASON" lines such as
// "[mp4 @ 0x55d0c8] ... : No space left on device" or "Error writing trailer of x.mp4: No space left on
// device". The last such line gives REASON; without one, the last line as it is.
std::string EncoderReason(const std::string& log) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < log.size()) {
    size_t end = log.find('\n', start);
    if (end == std::string::npos) end = log.size();
    std::string line = log.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) lines.push_back(line);
    start = end + 1;
  }
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    const size_t colon = it->rfind(": ");
    if (colon != std::string::npos && colon + 2 < it->size()) return it->substr(colon + 2);
  }
  return lines.empty() ? "" : lines.back();
}

}  // namespace

VideoWriter::VideoWriter(const std::string& path, double fps, cv::Size size) : path_(path), size_(size) {
  if (size.width < 2 || size.height < 2 || size.width % 2 || size.height % 2)
    throw RunError(fmt::format("cannot create {}: H.264 in 4:2:0 needs an even width and height, not {} x {}", path,
                               size.width, size.height));
  const std::string ffmpeg = Ffmpeg();
  if (::access(ffmpeg.c_str(), X_OK) != 0)
    throw RunError("cannot create " + path + ": " + ffmpeg + " not found (Debian package ffmpeg)");
  // Created here, so that an unwritable folder is named with its reason before any frame is encoded.
  const int out_fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (out_fd < 0) throw RunError("cannot create " + path + ": " + std::strerror(errno));
  ::close(out_fd);
  // A dead encoder must surface as an error from Write(), not as SIGPIPE killing this process.
  ::signal(SIGPIPE, SIG_IGN);

  // A keyframe, and so a fragment, every second of video: what a crash or a full disk can lose.
  const std::string keyframe_interval = std::to_string(std::max(1L, std::lround(fps)));
  // Fragmented MP4: the empty moov up front, then self-contained fragments (browsers play these; the
  // default-base-moof form is the one Media Source Extensions require). -flush_packets 1: each fragment
  // goes to the file when it is complete, not when ffmpeg's 32 KiB output buffer happens to fill.
  // "file:" keeps a ':' or a leading '-' in the path from being read as a protocol or an option.
  const std::vector<std::string> args = {ffmpeg,
                                         "-hide_banner",
                                         "-nostats",
                                         "-loglevel",
                                         "error",
                                         "-y",
                                         "-f",
                                         "rawvideo",
                                         "-pix_fmt",
                                         "bgr24",
                                         "-s",
                                         fmt::format("{}x{}", size.width, size.height),
                                         "-r",
                                         fmt::format("{:.9g}", fps),
                                         "-i",
                                         "-",
                                         "-an",
                                         "-c:v",
                                         "libx264",
                                         "-preset",
                                         "ultrafast",
                                         "-threads",
                                         "1",
                                         "-pix_fmt",
                                         "yuv420p",
                                         "-g",
                                         keyframe_interval,
                                         "-f",
                                         "mp4",
                                         "-movflags",
                                         "+frag_keyframe+empty_moov+default_base_moof",
                                         "-flush_packets",
                                         "1",
                                         "-fflags",
                                         "+bitexact",
                                         "-flags:v",
                                         "+bitexact",
                                         "file:" + path};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  int input[2];
  if (::pipe2(input, O_CLOEXEC) != 0)
    throw RunError("cannot create " + path + ": cannot make a pipe: " + std::strerror(errno));
  // ffmpeg's messages go to memory, not to a file beside the video: they must survive a full disk.
  log_fd_ = ::memfd_create("ffmpeg-messages", MFD_CLOEXEC);
  if (log_fd_ < 0) {
    const int e = errno;
    ::close(input[0]);
    ::close(input[1]);
    throw RunError("cannot create " + path + ": cannot keep the encoder's messages: " + std::strerror(e));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, input[0], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log_fd_, 2);
  const int rc = ::posix_spawn(&encoder_, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(input[0]);
  if (rc != 0) {
    ::close(input[1]);
    ::close(log_fd_);
    throw RunError("cannot create " + path + ": cannot start " + ffmpeg + ": " + std::strerror(rc));
  }
  input_fd_ = input[1];
  for (int i = 0; i < kQueue; ++i) {
    buffers_.emplace_back(size.height, size.width, CV_8UC3);
    free_.push_back(i);
  }
  writer_ = std::thread(&VideoWriter::WriterLoop, this);
}

void VideoWriter::WriterLoop() {
  const size_t bytes = static_cast<size_t>(size_.width) * size_.height * 3;
  while (true) {
    int b;
    bool failed;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return !full_.empty() || closing_; });
      if (full_.empty()) return;  // closing and nothing left
      b = full_.front();
      failed = failed_;
    }
    // Once the encoder has stopped, queued frames are dropped: nobody reads them.
    const bool ok = failed || WriteAll(input_fd_, buffers_[static_cast<size_t>(b)].data, bytes);
    {
      std::lock_guard<std::mutex> lock(mu_);
      full_.pop_front();
      free_.push_back(b);
      if (!ok) failed_ = true;
    }
    cv_.notify_all();
  }
}

VideoWriter::~VideoWriter() {
  try {
    Close();
  } catch (const RunError& e) {
    // std::fprintf: fmt::print throws when stderr cannot be written, and a destructor must not throw.
    std::fprintf(stderr, "%s\n", e.what());  // the video is cut: say so even without a Close() call
  }
}

void VideoWriter::Write(const cv::Mat& frame) {
  MRVS_CHECK(frame.size() == size_, "video frame size differs from the writer's for " + path_);
  MRVS_CHECK(frame.type() == CV_8UC3 || frame.type() == CV_8UC1, "video frames must be CV_8UC3 or CV_8UC1");
  if (!error_.empty()) throw RunError(error_);
  if (encoder_ < 0) throw RunError("video " + path_ + " is already closed");
  int b;
  {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !free_.empty() || failed_; });
    if (failed_) {
      lock.unlock();
      Finish();  // ffmpeg has exited (it closed its input): its messages say why
      reported_ = true;
      throw RunError(error_);
    }
    b = free_.front();
    free_.pop_front();
  }
  cv::Mat& dst = buffers_[static_cast<size_t>(b)];
  if (frame.type() == CV_8UC1)
    cv::cvtColor(frame, dst, cv::COLOR_GRAY2BGR);
  else
    frame.copyTo(dst);
  {
    std::lock_guard<std::mutex> lock(mu_);
    full_.push_back(b);
  }
  cv_.notify_all();
  ++frames_;
}

void VideoWriter::Drain() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return full_.empty() || failed_; });
}

void VideoWriter::Finish() {
  if (encoder_ < 0) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
  }
  cv_.notify_all();
  if (writer_.joinable()) writer_.join();
  ::close(input_fd_);  // the end of the input: ffmpeg writes the last fragment and exits
  input_fd_ = -1;
  int status = 0;
  pid_t waited;
  while ((waited = ::waitpid(encoder_, &status, 0)) < 0 && errno == EINTR) {
  }
  const int wait_errno = errno;
  encoder_ = -1;
  const std::string log = ReadAll(log_fd_);
  ::close(log_fd_);
  log_fd_ = -1;
  if (waited < 0) {
    error_ = path_ + ": encoder failed: cannot wait for ffmpeg: " + std::strerror(wait_errno);
    return;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !failed_) return;
  std::string reason = EncoderReason(log);
  if (reason.empty()) {
    if (WIFSIGNALED(status))
      reason = fmt::format("ffmpeg killed by signal {}", WTERMSIG(status));
    else if (WEXITSTATUS(status) != 0)
      reason = fmt::format("ffmpeg exit status {}", WEXITSTATUS(status));
    else
      reason = "ffmpeg stopped reading frames";
  }
  error_ = path_ + ": encoder failed: " + reason;
}

void VideoWriter::Close() {
  Finish();
  if (!error_.empty() && !reported_) {
    reported_ = true;
    throw RunError(error_);
  }
}

}  // namespace mrvs::io
