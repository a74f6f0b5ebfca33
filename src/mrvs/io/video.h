#pragma once
// H.264 MP4 video, playable in a browser (yuv420p, constrained baseline). Frames are encoded in this
// process by libx264 (preset ultrafast, one thread, no lookahead) on a writer thread of their own, fed
// from a small queue of frame buffers (allocated once), so Write() costs a copy, not the encoder's time,
// unless the queue is full. No encoder process: starting Debian's ffmpeg cost about 0.1 CPU seconds per
// video (its 215 shared libraries), and the pipe to it copied every raw frame twice more.
//
// The file stays playable whatever happens to the process or the disk: it is a fragmented MP4 (an empty
// moov first, then one moof + mdat per frame, each written whole by one write(2)), so a killed process
// loses only the frames still in the queue, and a full disk only the frame being written (the file is cut
// back to its last whole fragment). A keyframe every second of video, for seeking. The same frames give
// the same bytes. A failure is one line with its reason.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

namespace mrvs::io {

class VideoWriter {
 public:
  /// Creates `path` and writes its header. RunError "cannot create PATH: REASON" if the file cannot be
  /// created or written, or if the size is not even.
  VideoWriter(const std::string& path, double fps, cv::Size size);
  /// Closes; a failure here is printed on stderr (a destructor does not throw): call Close() to get it.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame: BGR (CV_8UC3) or grey (CV_8UC1), of the size given at construction.
  /// RunError "PATH: encoder failed: REASON" if the writer has failed (REASON e.g. "No space left on
  /// device"); the writer stays failed and every later Write() throws the same.
  void Write(const cv::Mat& frame);
  /// What makes a frame from a source image, on the writer thread: fills `bgr` (CV_8UC3, the writer's
  /// size) from `source`. A RunError it throws fails the writer with its message as the reason.
  using Prepare = std::function<void(const cv::Mat& source, cv::Mat& bgr)>;
  /// Appends the frame that `prepare` makes from `source` (any size and type), copied now: the caller pays
  /// a copy of its image, and the scaling, conversion and drawing run beside it, in order with the
  /// other frames. Fails as Write(frame) does.
  void Write(const cv::Mat& source, Prepare prepare);
  /// Waits until every queued frame is encoded and in the file.
  void Drain();
  /// Encodes what is queued and closes the file. RunError "PATH: encoder failed: REASON" if it failed;
  /// after a failure already thrown by Write() it does not throw again.
  void Close();
  int frames() const { return frames_; }
  const std::string& path() const { return path_; }

  /// The encoder and the MP4 fragments (video.cc).
  struct Encoder;

 private:
  void WriterLoop();
  void Enqueue(const cv::Mat& frame, Prepare prepare);  // waits for a free buffer; throws a failure
  // Joins the writer thread, ends the stream, closes the file; sets error_ if anything failed.
  void Finish();

  std::string path_;
  cv::Size size_;
  std::unique_ptr<Encoder> encoder_;  // null once finished
  int frames_ = 0;
  std::string error_;      // set by the writer thread under mu_, or by Finish()
  bool reported_ = false;  // error_ has been thrown once
  // Queue of frame buffers: `free_` ready to fill, `full_` waiting for the writer thread (the front one
  // stays in `full_` until it is in the file, so that Drain() waits for it). Deep enough that a burst of
  // frames (a keyframe costs several times a P frame) never waits for the encoder. Buffers are allocated
  // at once but touched only when filled (16 x 0.9 MB at 640 x 480), and the buffer freed last is filled
  // first: a queue that stays short touches only the few buffers it needs (a fresh page costs a fault).
  static constexpr int kQueue = 16;
  std::vector<cv::Mat> buffers_;
  std::vector<Prepare> prepare_;  // per buffer: empty for a frame given whole
  cv::Mat prepared_;              // the frame a Prepare makes (writer thread)
  std::deque<int> free_, full_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool closing_ = false;
  bool failed_ = false;  // the writer thread met an error (error_ says which)
  std::thread writer_;
};

}  // namespace mrvs::io
