#include "mrvs/io/video.h"

#include <signal.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs::io {

namespace {

std::string Ffmpeg() {
  const char* env = std::getenv("MRVS_FFMPEG");
  return env && *env ? env : "/usr/bin/ffmpeg";
}

}  // namespace

VideoWriter::VideoWriter(const std::string& path, double fps, cv::Size size) : path_(path), size_(size) {
  const std::string ffmpeg = Ffmpeg();
  if (!std::filesystem::exists(ffmpeg)) throw RunError("cannot write " + path + ": " + ffmpeg + " not found (Debian package ffmpeg)");
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw RunError("cannot write " + path + ": no such folder");
  // A dead encoder must surface as an error from Write(), not as SIGPIPE killing this process.
  ::signal(SIGPIPE, SIG_IGN);
  char fps_text[32];
  std::snprintf(fps_text, sizeof(fps_text), "%.9g", fps);
  const std::string cmd = ShellQuote(ffmpeg) + " -loglevel error -y -f rawvideo -pix_fmt bgr24 -s " +
                          std::to_string(size.width) + "x" + std::to_string(size.height) + " -r " + fps_text +
                          " -i - -an -c:v libx264 -preset ultrafast -threads 1 -pix_fmt yuv420p"
                          " -movflags +faststart -fflags +bitexact -flags:v +bitexact " +
                          ShellQuote(path) + " 2>>" + ShellQuote(path + ".log");
  pipe_ = ::popen(cmd.c_str(), "w");
  if (!pipe_) throw RunError("cannot start the video encoder for " + path);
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
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return !full_.empty() || closing_; });
      if (full_.empty()) return;  // closing and nothing left
      b = full_.front();
    }
    const bool ok = std::fwrite(buffers_[static_cast<size_t>(b)].data, 1, bytes, pipe_) == bytes;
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
  } catch (const RunError&) {
    // Destructors do not throw; Close() called explicitly reports the failure.
  }
}

void VideoWriter::Write(const cv::Mat& frame) {
  MRVS_CHECK(frame.size() == size_, "video frame size differs from the writer's for " + path_);
  MRVS_CHECK(frame.type() == CV_8UC3 || frame.type() == CV_8UC1, "video frames must be CV_8UC3 or CV_8UC1");
  if (!pipe_) throw RunError("video " + path_ + " is already closed");
  int b;
  {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !free_.empty() || failed_; });
    if (failed_) throw RunError("the video encoder for " + path_ + " stopped (see " + path_ + ".log)");
    b = free_.front();
    free_.pop_front();
  }
  cv::Mat& dst = buffers_[static_cast<size_t>(b)];
  if (frame.type() == CV_8UC1) cv::cvtColor(frame, dst, cv::COLOR_GRAY2BGR);
  else frame.copyTo(dst);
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

void VideoWriter::Close() {
  if (!pipe_) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
  }
  cv_.notify_all();
  if (writer_.joinable()) writer_.join();
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  std::error_code ec;
  if (status == 0 && !failed_) {
    if (std::filesystem::exists(path_ + ".log") && std::filesystem::file_size(path_ + ".log", ec) == 0)
      std::filesystem::remove(path_ + ".log", ec);
    return;
  }
  throw RunError("the video encoder failed for " + path_ + " (exit " +
                 std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ", see " + path_ + ".log)");
}

}  // namespace mrvs::io
