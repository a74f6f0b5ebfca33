#pragma once
// H.264 MP4 video, playable in a browser (yuv420p, constrained baseline, moov atom first). Frames are
// piped raw to an `ffmpeg` process (Debian's ffmpeg, libx264, preset ultrafast, one thread), which
// encodes them in parallel with the caller. A writer thread feeds the pipe from a small queue of frame
// buffers (allocated once), so Write() costs a copy, not the encoder's time, unless the queue is full. Because the encoder is its own process, the file is
// finalised even when the writing process dies: ffmpeg sees the end of its input and closes the file.
// The same frames give the same bytes.
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

namespace mrvs::io {

class VideoWriter {
 public:
  /// Starts the encoder. RunError if ffmpeg cannot be started ($MRVS_FFMPEG, default /usr/bin/ffmpeg).
  VideoWriter(const std::string& path, double fps, cv::Size size);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame: BGR (CV_8UC3) or grey (CV_8UC1), of the size given at construction.
  /// RunError if the encoder has died.
  void Write(const cv::Mat& frame);
  /// Waits until every queued frame reached the encoder (for timing a frame's whole cost).
  void Drain();
  /// Ends the input and waits for the encoder to finalise the file. RunError if it failed.
  void Close();
  int frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  cv::Size size_;
  void WriterLoop();

  std::FILE* pipe_ = nullptr;
  int frames_ = 0;
  // Queue of frame buffers: `free_` ready to fill, `full_` waiting for the writer thread.
  static constexpr int kQueue = 4;
  std::vector<cv::Mat> buffers_;
  std::deque<int> free_, full_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool closing_ = false;
  bool failed_ = false;
  std::thread writer_;
};

}  // namespace mrvs::io
