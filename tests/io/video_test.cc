#include "mrvs/io/video.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/process.h"
#include "mrvs/test/failure_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::io {
namespace {

using test::FreshDir;
using test::ReadFile;
using test::RunErrorOf;

// Frame i of a test clip: a disc moving across a grey field.
cv::Mat ClipFrame(int i) {
  cv::Mat m(240, 320, CV_8UC3, cv::Scalar(200, 200, 200));
  cv::circle(m, {40 + 4 * (i % 60), 120}, 15, {0, 0, 0}, -1, cv::LINE_AA);
  return m;
}

// Writes the first `frames` frames of the test clip to `path`, which it returns.
std::string WriteClip(const std::string& path, int frames) {
  VideoWriter w(path, 25.0, cv::Size(320, 240));
  for (int i = 0; i < frames; ++i) w.Write(ClipFrame(i));
  EXPECT_EQ(w.frames(), frames);
  return path;
}

// Frames that ffprobe decodes from the file (-1 when it cannot read it at all).
int FfprobeFrames(const std::string& path) {
  std::string out;
  const ChildProcess c = RunCaptured("ffprobe",
                                     {"/usr/bin/ffprobe", "-v", "quiet", "-count_frames", "-select_streams", "v:0",
                                      "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", path},
                                     &out);
  return c.ok() && !out.empty() && out[0] >= '0' && out[0] <= '9' ? std::atoi(out.c_str()) : -1;
}

TEST(Video, WritesPlayableH264WithEveryFrame) {
  const std::string path = WriteClip(FreshDir() + "/clip.mp4", 30);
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
  const std::string dir = FreshDir();
  EXPECT_EQ(ReadFile(WriteClip(dir + "/a.mp4", 12)), ReadFile(WriteClip(dir + "/b.mp4", 12)));
}

TEST(Video, OddSizeIsRefusedWithTheReason) {
  const std::string path = FreshDir() + "/odd.mp4";
  EXPECT_EQ(RunErrorOf([&] { VideoWriter(path, 25.0, cv::Size(64, 63)); }),
            "cannot create " + path + ": H.264 in 4:2:0 needs an even width and height, not 64 x 63");
}

TEST(Video, UnwritablePathIsARunError) {
  EXPECT_EQ(RunErrorOf([] { VideoWriter("/nonexistent/dir/x.mp4", 25.0, cv::Size(64, 64)); }),
            "cannot create /nonexistent/dir/x.mp4: No such file or directory");
  const std::string file = FreshDir() + "/not_a_folder";
  std::ofstream(file) << "x";
  EXPECT_EQ(RunErrorOf([&] { VideoWriter(file + "/world.mp4", 25.0, cv::Size(64, 64)); }),
            "cannot create " + file + "/world.mp4: Not a directory");
}

// "K" or "_" for each packet, in order, as ffprobe reads the file.
std::string FfprobeKeyFlags(const std::string& path) {
  std::string out;
  const ChildProcess c = RunCaptured("ffprobe",
                                     {"/usr/bin/ffprobe", "-v", "quiet", "-select_streams", "v:0", "-show_entries",
                                      "packet=flags", "-of", "csv=p=0", path},
                                     &out);
  std::string flags;
  if (!c.ok()) return flags;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) flags += line[0] == 'K' ? 'K' : '_';
  return flags;
}

TEST(Video, IsFragmentedWithAFragmentPerFrameAndAKeyframeEverySecond) {
  const std::string path = WriteClip(FreshDir() + "/fragments.mp4", 60);
  const std::string bytes = ReadFile(path);
  // An empty moov first, then one moof per frame.
  EXPECT_EQ(bytes.substr(4, 4), "ftyp");
  EXPECT_NE(bytes.find("moov"), std::string::npos);
  size_t moofs = 0;
  for (size_t at = bytes.find("moof"); at != std::string::npos; at = bytes.find("moof", at + 4)) ++moofs;
  EXPECT_EQ(moofs, 60u);
  EXPECT_EQ(FfprobeFrames(path), 60);
  // Keyframes at frames 0, 25 and 50 (25 fps), and nowhere else.
  std::string expected(60, '_');
  expected[0] = expected[25] = expected[50] = 'K';
  EXPECT_EQ(FfprobeKeyFlags(path), expected);
}

// Mean PSNR (dB) of a video's decoded frames against `frames` (0 if it has another number of frames).
double MeanPsnr(const std::string& path, const std::vector<cv::Mat>& frames) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  double sum = 0.0;
  size_t n = 0;
  for (cv::Mat f; cap.read(f); ++n) {
    if (n >= frames.size()) return 0.0;
    sum += cv::PSNR(f, frames[n]);
  }
  return n == frames.size() ? sum / static_cast<double>(n) : 0.0;
}

// The decoded frames keep the picture as well as Debian's ffmpeg does with the same encoder and settings
// (libx264, ultrafast, CRF 23, bgr24 to yuv420p by libswscale), an independent path from the same frames:
// a coloured disc and a rectangle on a coloured field, where 4:2:0 itself loses most (about 32 dB). At
// most 1 dB below ffmpeg's: a swapped or shifted chroma plane, or another colour matrix, costs several.
TEST(Video, KeepsThePictureAsFfmpegDoes) {
  const std::string dir = FreshDir();
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 30; ++i) {
    cv::Mat m(240, 320, CV_8UC3, cv::Scalar(40 + 3 * i, 120, 200 - 2 * i));
    cv::circle(m, {40 + 8 * i, 120}, 30, {20, 200, 60}, -1, cv::LINE_AA);
    cv::rectangle(m, {200, 20}, {300, 80}, {230, 30, 30}, -1);
    frames.push_back(m);
  }
  {
    VideoWriter w(dir + "/mrvs.mp4", 25.0, cv::Size(320, 240));
    for (const cv::Mat& m : frames) w.Write(m);
    w.Close();
  }
  {
    std::ofstream raw(dir + "/frames.bgr", std::ios::binary);
    for (const cv::Mat& m : frames)
      raw.write(reinterpret_cast<const char*>(m.data), static_cast<std::streamsize>(m.total() * 3));
  }
  const ChildProcess c = RunCaptured("ffmpeg", {"/usr/bin/ffmpeg",
                                                "-v",
                                                "error",
                                                "-y",
                                                "-f",
                                                "rawvideo",
                                                "-pix_fmt",
                                                "bgr24",
                                                "-s",
                                                "320x240",
                                                "-r",
                                                "25",
                                                "-i",
                                                dir + "/frames.bgr",
                                                "-c:v",
                                                "libx264",
                                                "-preset",
                                                "ultrafast",
                                                "-threads",
                                                "1",
                                                "-pix_fmt",
                                                "yuv420p",
                                                "-g",
                                                "25",
                                                dir + "/ffmpeg.mp4"});
  ASSERT_TRUE(c.ok()) << c.last_line;
  const double ours = MeanPsnr(dir + "/mrvs.mp4", frames);
  const double ffmpeg = MeanPsnr(dir + "/ffmpeg.mp4", frames);
  ASSERT_GT(ffmpeg, 25.0);
  EXPECT_GT(ours, ffmpeg - 1.0) << "ffmpeg's " << ffmpeg << " dB";
  std::printf("PSNR: %.2f dB, ffmpeg's %.2f dB\n", ours, ffmpeg);
}

// A frame prepared on the writer thread from a source image gives the bytes of the same frame made by the
// caller and written whole; a Prepare that fails fails the writer with its reason.
TEST(Video, PreparedFramesAreTheFramesTheyMake) {
  const std::string dir = FreshDir();
  const auto make = [](const cv::Mat& grey, cv::Mat& bgr) {
    cv::resize(grey, bgr, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
    cv::cvtColor(bgr.clone(), bgr, cv::COLOR_GRAY2BGR);
    cv::circle(bgr, {160, 120}, 20, {0, 0, 255}, 2, cv::LINE_AA);
  };
  {
    VideoWriter whole(dir + "/whole.mp4", 25.0, cv::Size(320, 240));
    VideoWriter prepared(dir + "/prepared.mp4", 25.0, cv::Size(320, 240));
    for (int i = 0; i < 30; ++i) {
      cv::Mat grey;
      cv::cvtColor(ClipFrame(i), grey, cv::COLOR_BGR2GRAY);
      cv::resize(grey, grey, cv::Size(480, 360));  // a source larger than the video
      cv::Mat bgr;
      make(grey, bgr);
      whole.Write(bgr);
      prepared.Write(grey, make);
      grey.setTo(0);  // the writer keeps its own copy
    }
  }
  EXPECT_EQ(FfprobeFrames(dir + "/prepared.mp4"), 30);
  EXPECT_EQ(ReadFile(dir + "/prepared.mp4"), ReadFile(dir + "/whole.mp4"));

  VideoWriter w(dir + "/failed.mp4", 25.0, cv::Size(64, 48));
  const cv::Mat m(48, 64, CV_8UC1, cv::Scalar(100));
  const std::string error = RunErrorOf([&] {
    w.Write(m, [](const cv::Mat&, cv::Mat&) { throw RunError("no picture today"); });
    w.Drain();
    w.Write(m);
  });
  EXPECT_EQ(error, dir + "/failed.mp4: encoder failed: no picture today");
  EXPECT_EQ(RunErrorOf([&] { w.Close(); }), "no error") << "thrown once";
}

// Killing the process that writes the video loses no frame already encoded: every frame is a whole
// fragment in the file once it is encoded (after Drain(), all of them). Killed while it still encodes,
// the file holds a whole prefix of the frames and plays.
TEST(Video, KilledWriterLeavesEveryEncodedFrame) {
  const std::string dir = FreshDir();
  for (const bool drained : {true, false}) {
    const std::string path = dir + (drained ? "/drained.mp4" : "/encoding.mp4");
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        VideoWriter w(path, 25.0, cv::Size(320, 240));
        for (int i = 0; i < 100; ++i) w.Write(ClipFrame(i));
        if (drained) w.Drain();
        if (::write(ready[1], "x", 1) != 1) _exit(1);
        while (true) ::pause();
      } catch (...) {
        _exit(1);  // never back into the test's code
      }
    }
    ::close(ready[1]);
    char c;
    const bool fed = ::read(ready[0], &c, 1) == 1;
    ::close(ready[0]);
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(fed) << "the child did not write its frames";
    ASSERT_TRUE(WIFSIGNALED(status));
    const int frames = FfprobeFrames(path);
    if (drained)
      EXPECT_EQ(frames, 100) << path;
    else
      EXPECT_TRUE(frames >= 0 && frames <= 100) << path << ": " << frames;
  }
}

// A file that cannot be written is named with the reason when it is created (its header is written
// then): /dev/full answers every write with ENOSPC.
TEST(Video, UnwritableFileIsNamedAtCreation) {
  EXPECT_EQ(RunErrorOf([] { VideoWriter("/dev/full", 25.0, cv::Size(64, 48)); }),
            "cannot create /dev/full: No space left on device");
}

// A write that fails on the way names the file and the reason; the writer stays failed, Close() throws
// it once, and the file keeps its whole fragments. In a child with a file size limit (the write fails
// with EFBIG), so that it needs no small disk.
TEST(Video, FailedWriteSaysWhyAndKeepsTheWholeFragments) {
  const std::string path = FreshDir() + "/limited.mp4";
  const std::string text = test::WithFileSizeLimit(64 * 1024, [&] {
    VideoWriter w(path, 25.0, cv::Size(320, 240));
    cv::Mat noise(240, 320, CV_8UC3);
    cv::RNG rng(1);
    const std::string error = RunErrorOf([&] {
      for (int i = 0; i < 10; ++i) w.Write(ClipFrame(i));
      for (int i = 0; i < 200; ++i) {
        rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
        w.Write(noise);
      }
      w.Close();
    });
    return error + "\n" + RunErrorOf([&] { w.Write(noise); }) + "\n" + RunErrorOf([&] { w.Close(); }) + "\n";
  });
  std::istringstream in(text);
  std::string error, again, close;
  std::getline(in, error);
  std::getline(in, again);
  std::getline(in, close);
  EXPECT_EQ(error, path + ": encoder failed: File too large");
  EXPECT_EQ(again, error) << "the writer stays failed";
  EXPECT_EQ(close, "no error") << "a failure is thrown once by Close()";
  // The ten frames of the clip are small (a few KB) and fit under the limit; the noise frames (tens of KB)
  // fill it within a few frames, and the one cut is cut away: the file ends where its last box ends.
  const std::string bytes = ReadFile(path);
  EXPECT_LE(bytes.size(), 64u * 1024);
  size_t at = 0;
  while (at + 8 <= bytes.size()) {
    const auto b = [&](size_t i) { return static_cast<size_t>(static_cast<unsigned char>(bytes[at + i])); };
    const size_t size = (b(0) << 24) | (b(1) << 16) | (b(2) << 8) | b(3);
    if (size < 8) break;
    at += size;
  }
  EXPECT_EQ(at, bytes.size()) << "the file ends inside a box";
  const int frames = FfprobeFrames(path);
  EXPECT_TRUE(frames >= 10 && frames < 210) << frames;
}

// A disk that fills up while the video is written: the error names the file and the reason, and the
// file still plays up to its last complete fragment (the 50 frames of the first two seconds, which are
// small; the noise frames after them fill the disk before their fragment is complete).
TEST(Video, FullDiskKeepsTheCompleteFragments) {
  const auto result = test::InOwnMount(test::Mount::kSmall, 1024, [](const std::string& dir) {
    const std::string path = dir + "/world.mp4";
    std::string error;
    {
      VideoWriter w(path, 25.0, cv::Size(320, 240));
      cv::Mat noise(240, 320, CV_8UC3);
      cv::RNG rng(1);
      error = RunErrorOf([&] {
        for (int i = 0; i < 50; ++i) w.Write(ClipFrame(i));
        for (int i = 0; i < 1000; ++i) {
          rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
          w.Write(noise);
        }
        w.Close();
      });
    }
    return error + "\n" + path + "\n" + std::to_string(FfprobeFrames(path));
  });
  if (!result) GTEST_SKIP() << "needs a mount namespace (root)";
  std::istringstream in(*result);
  std::string error, path, frames;
  std::getline(in, error);
  std::getline(in, path);
  std::getline(in, frames);
  EXPECT_EQ(error, path + ": encoder failed: No space left on device");
  EXPECT_GE(std::stoi(frames), 50);
}

TEST(Video, FileIsFinalisedWhenTheWriterIsDestroyedWithoutClose) {
  const std::string path = FreshDir() + "/dtor.mp4";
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
