#include "mrvs/io/video.h"

#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"

namespace mrvs::io {

VideoWriter::VideoWriter(const std::string& path, double fps, cv::Size size) : path_(path), size_(size) {
  const bool ok = writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, size,
                               {cv::VIDEOWRITER_PROP_IS_COLOR, 1});
  if (!ok || !writer_.isOpened()) throw RunError("cannot open the H.264 video writer for " + path);
}

VideoWriter::~VideoWriter() { Close(); }

void VideoWriter::Write(const cv::Mat& frame) {
  MRVS_CHECK(frame.size() == size_, "video frame size differs from the writer's for " + path_);
  if (frame.type() == CV_8UC1) {
    cv::cvtColor(frame, bgr_, cv::COLOR_GRAY2BGR);
    writer_.write(bgr_);
  } else {
    MRVS_CHECK(frame.type() == CV_8UC3, "video frames must be CV_8UC3 or CV_8UC1");
    writer_.write(frame);
  }
  ++frames_;
}

void VideoWriter::Close() {
  if (writer_.isOpened()) writer_.release();
}

}  // namespace mrvs::io
