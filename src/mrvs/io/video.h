#pragma once
// H.264 MP4 video (OpenCV's FFmpeg backend, fourcc avc1), playable in a browser. One frame per camera
// period; the writer is finalised (moov atom written) by Close() or the destructor, so a run that stops on
// an error or a signal still leaves a playable file.
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace mrvs::io {

class VideoWriter {
 public:
  /// RunError if the encoder cannot be opened.
  VideoWriter(const std::string& path, double fps, cv::Size size);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame: BGR (CV_8UC3) or grey (CV_8UC1, converted), of the size given at construction.
  void Write(const cv::Mat& frame);
  void Close();
  int frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  cv::Size size_;
  cv::VideoWriter writer_;
  cv::Mat bgr_;
  int frames_ = 0;
};

}  // namespace mrvs::io
