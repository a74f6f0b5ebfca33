// io::WritePng, checked by an independent decoder (OpenCV's imgcodecs reads the files back).
#include "mrvs/io/png.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mrvs/test/test_util.h"

namespace mrvs::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(Png, GreyAndColourImagesReadBackExactly) {
  const std::string dir = test::FreshDir();
  cv::RNG rng(7);
  for (int type : {CV_8UC1, CV_8UC3}) {
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(640, 480), cv::Size(17, 3)}) {
      SCOPED_TRACE(std::to_string(type) + " " + std::to_string(size.width) + "x" + std::to_string(size.height));
      cv::Mat image(size, type);
      rng.fill(image, cv::RNG::UNIFORM, 0, 256);
      const std::string path = dir + "/a.png";
      WritePng(path, image);
      const cv::Mat back = cv::imread(path, cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(back.empty());
      ASSERT_EQ(back.type(), type);
      ASSERT_EQ(back.size(), size);
      EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);  // lossless: every byte, channels in BGR order
      fs::remove(path);
    }
  }
}

TEST(Png, AnUnwritablePathIsNamedWithTheReason) {
  const cv::Mat image(4, 4, CV_8UC1, cv::Scalar(9));
  EXPECT_THAT(test::RunErrorOf([&] { WritePng("/nonexistent_dir/x.png", image); }),
              HasSubstr("cannot create /nonexistent_dir/x.png: No such file or directory"));
}

}  // namespace
}  // namespace mrvs::io
