#include "mrvs/pipeline/camera_server.h"

#include <gtest/gtest.h>

#include <string>

#include "mrvs/common/process.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/test/test_util.h"

namespace mrvs::pipeline {
namespace {

class CameraVideo : public test::ScratchDirTest {};

// "WIDTHxHEIGHT" of a video's first stream, as ffprobe reads the file.
std::string VideoSize(const std::string& path) {
  std::string out;
  const ChildProcess c = RunCaptured("ffprobe",
                                     {"/usr/bin/ffprobe", "-v", "quiet", "-select_streams", "v:0", "-show_entries",
                                      "stream=width,height", "-of", "csv=s=x:p=0", path},
                                     &out);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return c.ok() ? out : "unreadable";
}

std::string SizeOfCameraVideo(const std::string& dir, const std::vector<std::string>& sets) {
  const scenario::Scenario s = scenario::LoadScenario("config/default.yaml", sets);
  const std::string path = dir + "/camera.mp4";
  {
    CameraServer camera(s, path);
    mrvs::lcmt_mrvs_capture_request r{};
    r.p_WC_m[0] = s.target.center_m[0] + s.target.radius_m;
    r.p_WC_m[1] = s.target.center_m[1];
    r.depth_m = s.camera.depth_m;
    for (int i = 0; i < 3; ++i) {
      r.seq = i;
      r.t_sec = i * s.timing.output_period_sec;
      camera.Answer(r);
      camera.EncodeLast();
    }
    camera.Finish();
  }
  return VideoSize(path);
}

TEST_F(CameraVideo, OddSizesLoseTheirLastColumnOrRowAtTheCamerasScale) {
  // H.264 in 4:2:0 needs even sizes; an odd camera image used to stop the camera with ffmpeg's error.
  EXPECT_EQ(SizeOfCameraVideo(dir().string(),
                              {"camera.width_px=161", "camera.height_px=121", "camera.principal_point_px=[80, 60]"}),
            "160x120");
}

TEST_F(CameraVideo, AScaledVideoIsRoundedDownToEvenSizes) {
  EXPECT_EQ(SizeOfCameraVideo(dir().string(), {"output.camera_video_width_px=321"}), "320x240");
  EXPECT_EQ(SizeOfCameraVideo(dir().string(), {"output.camera_video_width_px=333"}),
            "332x248");  // 480 * 332 / 640 = 249
}

}  // namespace
}  // namespace mrvs::pipeline
