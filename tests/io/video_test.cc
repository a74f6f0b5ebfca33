#include "mrvs/io/video.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mrvs/common/error.h"

namespace mrvs::io {
namespace {

std::string WriteClip(const std::string& name, int frames) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  VideoWriter w(path, 25.0, cv::Size(320, 240));
  cv::Mat m(240, 320, CV_8UC3);
  for (int i = 0; i < frames; ++i) {
    m.setTo(cv::Scalar(200, 200, 200));
    cv::circle(m, {40 + 4 * i, 120}, 15, {0, 0, 0}, -1, cv::LINE_AA);
    w.Write(m);
  }
  EXPECT_EQ(w.frames(), frames);
  return path;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Video, WritesPlayableH264WithEveryFrame) {
  const std::string path = WriteClip("mrvs_video_test.mp4", 30);
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  int n = 0;
  cv::Mat f;
  while (cap.read(f)) ++n;
  EXPECT_EQ(n, 30);
  const int fourcc = static_cast<int>(cap.get(cv::CAP_PROP_FOURCC));
  const std::string codec = {char(fourcc & 255), char((fourcc >> 8) & 255), char((fourcc >> 16) & 255),
                             char((fourcc >> 24) & 255)};
  EXPECT_TRUE(codec == "avc1" || codec == "h264") << codec;
}

TEST(Video, SameFramesGiveSameBytes) {
  EXPECT_EQ(Slurp(WriteClip("mrvs_video_a.mp4", 12)), Slurp(WriteClip("mrvs_video_b.mp4", 12)));
}

TEST(Video, UnwritablePathIsARunError) {
  EXPECT_THROW(VideoWriter("/nonexistent/dir/x.mp4", 25.0, cv::Size(64, 64)), RunError);
}

TEST(Video, FileIsFinalisedWhenTheWriterIsDestroyedWithoutClose) {
  const std::string path = (std::filesystem::temp_directory_path() / "mrvs_video_dtor.mp4").string();
  {
    VideoWriter w(path, 25.0, cv::Size(64, 48));
    cv::Mat m(48, 64, CV_8UC1, cv::Scalar(100));
    for (int i = 0; i < 5; ++i) w.Write(m);
  }
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  int n = 0;
  for (cv::Mat f; cap.read(f);) ++n;
  EXPECT_EQ(n, 5);
}

}  // namespace
}  // namespace mrvs::io
