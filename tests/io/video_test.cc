#include "mrvs/io/video.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "io_test_util.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/process.h"

namespace mrvs::io {
namespace {

using testing::ErrorOf;
using testing::Slurp;

// Frame i of a test clip: a disc moving across a grey field.
cv::Mat ClipFrame(int i) {
  cv::Mat m(240, 320, CV_8UC3, cv::Scalar(200, 200, 200));
  cv::circle(m, {40 + 4 * (i % 60), 120}, 15, {0, 0, 0}, -1, cv::LINE_AA);
  return m;
}

std::string WriteClip(const std::string& name, int frames) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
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

// Polls until `done()` or `seconds` have passed.
bool WaitFor(const std::function<bool()>& done, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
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

TEST(Video, OddSizeIsRefusedWithTheReason) {
  EXPECT_EQ(ErrorOf([] { VideoWriter("/tmp/mrvs_odd.mp4", 25.0, cv::Size(64, 63)); }),
            "cannot create /tmp/mrvs_odd.mp4: H.264 in 4:2:0 needs an even width and height, not 64 x 63");
}

TEST(Video, UnwritablePathIsARunError) {
  EXPECT_EQ(ErrorOf([] { VideoWriter("/nonexistent/dir/x.mp4", 25.0, cv::Size(64, 64)); }),
            "cannot create /nonexistent/dir/x.mp4: No such file or directory");
  const std::string file = testing::FreshDir() + "/not_a_folder";
  std::ofstream(file) << "x";
  EXPECT_EQ(ErrorOf([&] { VideoWriter(file + "/world.mp4", 25.0, cv::Size(64, 64)); }),
            "cannot create " + file + "/world.mp4: Not a directory");
}

TEST(Video, IsFragmentedWithAKeyframeEverySecond) {
  const std::string path = WriteClip("mrvs_video_fragments.mp4", 60);
  const std::string bytes = Slurp(path);
  // An empty moov first, then one moof per keyframe: frames 0, 25 and 50 at 25 fps.
  EXPECT_EQ(bytes.substr(4, 4), "ftyp");
  size_t moofs = 0;
  for (size_t at = bytes.find("moof"); at != std::string::npos; at = bytes.find("moof", at + 4)) ++moofs;
  EXPECT_EQ(moofs, 3u);
  EXPECT_EQ(FfprobeFrames(path), 60);
}

// Killing the process that writes the video loses nothing: ffmpeg sees the end of its input and writes
// the last fragment. Killing ffmpeg too (the whole process group) loses only the fragment it was
// filling: at 25 fps with a keyframe every 25 frames, 100 frames make three complete fragments (the
// keyframes of frames 25, 50 and 75 closed them) and a fourth still open.
TEST(Video, KilledWriterLeavesEveryCompleteFragment) {
  const std::string dir = testing::FreshDir();
  for (const bool kill_encoder : {false, true}) {
    const std::string path = dir + (kill_encoder ? "/group_killed.mp4" : "/writer_killed.mp4");
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::setpgid(0, 0);  // ffmpeg joins this group: one kill reaches both
      try {
        VideoWriter w(path, 25.0, cv::Size(320, 240));
        for (int i = 0; i < 100; ++i) w.Write(ClipFrame(i));
        w.Drain();
        if (::write(ready[1], "x", 1) != 1) _exit(1);
        while (true) ::pause();
      } catch (...) {
        _exit(1);  // never back into the test's code
      }
    }
    ::setpgid(pid, pid);
    ::close(ready[1]);
    char c;
    const bool fed = ::read(ready[0], &c, 1) == 1;
    ::close(ready[0]);
    // With the encoder: once it has written the three fragments (it cannot write the fourth).
    const bool written = !kill_encoder || (fed && WaitFor([&] { return FfprobeFrames(path) == 75; }, 30));
    ::kill(kill_encoder ? -pid : pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(fed) << "the child did not write its frames";
    ASSERT_TRUE(written) << "ffmpeg did not write the three fragments";
    ASSERT_TRUE(WIFSIGNALED(status));
    // Gone once the group has no process left (ffmpeg is reaped by init).
    EXPECT_TRUE(WaitFor([&] { return ::kill(-pid, 0) != 0 && errno == ESRCH; }, 30));
    EXPECT_EQ(FfprobeFrames(path), kill_encoder ? 75 : 100) << path;
  }
}

// An encoder that cannot write names the reason, read from its own messages (not from a file beside the
// video, which a full disk would lose). /dev/full answers every write with ENOSPC.
TEST(Video, EncoderFailureSaysWhy) {
  std::string error;
  {
    VideoWriter w("/dev/full", 25.0, cv::Size(64, 48));
    cv::Mat m(48, 64, CV_8UC1, cv::Scalar(100));
    error = ErrorOf([&] {
      for (int i = 0; i < 200; ++i) w.Write(m);
      w.Close();
    });
    EXPECT_EQ(ErrorOf([&] { w.Write(m); }), error) << "the writer stays failed";
    EXPECT_EQ(ErrorOf([&] { w.Close(); }), "no error") << "a failure is thrown once by Close()";
  }
  EXPECT_EQ(error, "/dev/full: encoder failed: No space left on device");
}

// A disk that fills up while the video is written: the error names the file and the reason, and the
// file still plays up to its last complete fragment (the 50 frames of the first two seconds, which are
// small; the noise frames after them fill the disk before their fragment is complete).
TEST(Video, FullDiskKeepsTheCompleteFragments) {
  const auto result = testing::InOwnMount(testing::Mount::kSmall, 1024, [](const std::string& dir) {
    const std::string path = dir + "/world.mp4";
    std::string error;
    {
      VideoWriter w(path, 25.0, cv::Size(320, 240));
      cv::Mat noise(240, 320, CV_8UC3);
      cv::RNG rng(1);
      error = ErrorOf([&] {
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
