// WorldVideo: world.mp4 drawn in a thread of its own gives the bytes of the same view drawn in line, and an
// encoder that fails reaches the frame loop as one error.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mrvs/common/error.h"
#include "mrvs/io/video.h"
#include "mrvs/pipeline/run_logger.h"
#include "mrvs/pipeline/world_view.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/scenario/target.h"
#include "mrvs/test/failure_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::pipeline {
namespace {

// Frame i of a run: the camera lagging the target by a little, the error trace sampled every 1 ms.
WorldFrame FrameAt(const scenario::TargetTrajectory& target, int i) {
  const double t = 0.04 * i;
  const Eigen::Vector2d p_WO = target.Position(t);
  return {t,
          Eigen::Vector2d(0.3 + 0.01 * i, 1.6 - 0.005 * i),
          p_WO - Eigen::Vector2d(0.002, 0.001),
          p_WO,
          0.01 * i,
          i % 7 != 3,
          i > 20};
}

TEST(WorldVideo, DrawsTheImagesOfTheViewDrawnInLine) {
  const scenario::Scenario s = scenario::LoadScenario("config/default.yaml");
  const scenario::TargetTrajectory target(s.target);
  const std::string dir = test::FreshDir();
  const int frames = 60;
  {
    WorldView view(s);
    io::VideoWriter video(dir + "/inline.mp4", 25.0, cv::Size(WorldView::kWidth, WorldView::kHeight));
    for (int i = 0; i < frames; ++i) {
      for (int k = 0; k < 40; ++k) view.AddError(0.04 * i + 0.001 * k, 0.01 * std::exp(-0.1 * i) + 1e-5 * k);
      video.Write(view.Draw(FrameAt(target, i)));
    }
    video.Close();
  }
  {
    WorldVideo video(s, dir + "/threaded.mp4");
    for (int i = 0; i < frames; ++i) {
      for (int k = 0; k < 40; ++k) video.AddError(0.04 * i + 0.001 * k, 0.01 * std::exp(-0.1 * i) + 1e-5 * k);
      video.Submit(FrameAt(target, i));
    }
    EXPECT_EQ(video.Close(), "");
  }
  const std::string a = test::ReadFile(dir + "/inline.mp4"), b = test::ReadFile(dir + "/threaded.mp4");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the threaded view's video differs (" << a.size() << " vs " << b.size() << " bytes)";
}

// /dev/full answers every write of the encoder with ENOSPC: the loop hears of it at a later hand-over, and
// Close gives the same reason once.
// The encoder fails on the way (world.mp4 may not grow past 64 KiB: RLIMIT_FSIZE in a child process,
// so that a write past it fails with EFBIG after the file was created): the next Submit stops the loop
// with the reason, and Close gives it once.
TEST(WorldVideo, AFailedEncoderStopsTheLoopWithItsReason) {
  const std::string path = test::FreshDir() + "/world.mp4";
  const std::string out = test::WithFileSizeLimit(64 * 1024, [&] {
    const scenario::Scenario s = scenario::LoadScenario("config/default.yaml");
    const scenario::TargetTrajectory target(s.target);
    WorldVideo video(s, path);
    std::string error;
    try {
      for (int i = 0; i < 2000; ++i) video.Submit(FrameAt(target, i));
    } catch (const RunError& e) {
      error = e.what();
    }
    const std::string first = video.Close();
    return error + "\n" + first + "\n" + video.Close() + "\n";
  });
  const std::string reason = path + ": encoder failed: File too large";
  EXPECT_EQ(out, reason + "\n" + reason + "\n\n") << "closed once";
}

}  // namespace
}  // namespace mrvs::pipeline
