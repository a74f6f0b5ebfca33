#pragma once
// H.264 MP4 video, playable in a browser (yuv420p, constrained baseline). Frames are piped raw to an
// `ffmpeg` process (Debian's ffmpeg, libx264, preset ultrafast, one thread), which encodes them in
// parallel with the caller. A writer thread feeds the pipe from a small queue of frame buffers (allocated
// once), so Write() costs a copy, not the encoder's time, unless the queue is full.
//
// The file stays playable whatever happens to the processes or the disk: it is a fragmented MP4 (an
// empty moov first, then one moof + mdat per second of video, each starting at a keyframe), so a killed
// encoder or a full disk loses only the fragment being written. Because the encoder is its own process,
// the file is even finalised when the writing process alone dies: ffmpeg sees the end of its input.
// The same frames give the same bytes. ffmpeg's messages are kept (in memory, so that a full disk cannot
// lose them) and a failure is one line with ffmpeg's reason.
#include <sys/types.h>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

namespace mrvs::io {

class VideoWriter {
 public:
  /// Creates `path` and starts the encoder. RunError "cannot create PATH: REASON" if the file cannot be
  /// created, or if ffmpeg cannot be started ($MRVS_FFMPEG, default /usr/bin/ffmpeg).
  VideoWriter(const std::string& path, double fps, cv::Size size);
  /// Closes; a failure here is printed on stderr (a destructor does not throw): call Close() to get it.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame: BGR (CV_8UC3) or grey (CV_8UC1), of the size given at construction.
  /// RunError "PATH: encoder failed: REASON" if the encoder has stopped (REASON: ffmpeg's, e.g.
  /// "No space left on device"); the writer stays failed and every later Write() throws the same.
  void Write(const cv::Mat& frame);
  /// Waits until every queued frame reached the encoder (for timing a frame's whole cost).
  void Drain();
  /// Ends the input and waits for the encoder to finalise the file. RunError "PATH: encoder failed:
  /// REASON" if it failed; after a failure already thrown by Write() it does not throw again.
  void Close();
  int frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  void WriterLoop();
  // Ends the input, joins the writer thread, reaps ffmpeg; sets error_ if anything failed.
  void Finish();

  std::string path_;
  cv::Size size_;
  int input_fd_ = -1;   // write end of ffmpeg's stdin
  int log_fd_ = -1;     // ffmpeg's stderr, an in-memory file
  pid_t encoder_ = -1;  // ffmpeg; -1 once reaped
  int frames_ = 0;
  std::string error_;
  bool reported_ = false;  // error_ has been thrown once
  // Queue of frame buffers: `free_` ready to fill, `full_` waiting for the writer thread.
  // Deep enough to cover ffmpeg's own start-up (loading its libraries, about 0.3 s): with 4 buffers the
  // fifth frame waited for it, and so did the run. Buffers are allocated at once but touched only when
  // filled (32 x 0.9 MB at 640 x 480).
  static constexpr int kQueue = 32;
  std::vector<cv::Mat> buffers_;
  std::deque<int> free_, full_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool closing_ = false;
  bool failed_ = false;  // a write to the encoder failed (it has stopped)
  std::thread writer_;
};

}  // namespace mrvs::io
