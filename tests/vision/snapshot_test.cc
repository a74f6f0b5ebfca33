// mrvs_camera snapshot, run for real: the printed JSON against the camera model and the extractor's budget,
// the PNG against a renderer built here from the same scenario (same bytes across processes), and the
// exact text of its usage errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mrvs/io/json.h"
#include "mrvs/render/scene_renderer.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/test/test_util.h"
#include "mrvs/vision/camera_model.h"

namespace mrvs {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kApp = std::string(MRVS_BINARY_DIR) + "/bin/mrvs_camera";

struct AppRun {
  int exit_code = -1;
  std::string out, err;
};

// Runs `mrvs_camera snapshot ARGS`, its stdout and stderr captured in files in `dir`, the running test's
// own folder (ctest runs the tests of this file in parallel processes).
AppRun Snapshot(const std::string& dir, const std::string& args) {
  const std::string out = dir + "/out.txt", err = dir + "/err.txt";
  const std::string cmd = kApp + " snapshot --config config/default.yaml " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  AppRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::ReadFile(out);
  r.err = test::ReadFile(err);
  return r;
}

TEST(Snapshot, PrintsTheFeatureAndWritesTheFrame) {
  const std::string dir = test::FreshDir();
  for (const std::string backend : {"opencv", "visp_dot2"}) {
    const std::string png = dir + "/frame_" + backend + ".png";
    const AppRun r = Snapshot(dir, "--set feature.backend=" + backend +
                                       " --p_WC 0.2854,0.4022 --theta 0.3 --p_WO 0.3012,0.3871 --out " + png);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::Json j = io::ParseJson(r.out);
    const scenario::Scenario s = scenario::LoadScenario("config/default.yaml", {"feature.backend=" + backend});
    const vision::CameraModel model(s.camera);
    const Eigen::Vector2d p_WC(0.2854, 0.4022), p_WO(0.3012, 0.3871);
    const Eigen::Vector2d truth = model.Project(p_WC, 0.3, p_WO);
    EXPECT_TRUE(j.at("valid").get<bool>()) << r.out;
    EXPECT_EQ(j.at("backend").get<std::string>(), backend);
    EXPECT_NEAR(j.at("u_true_px").get<double>(), truth.x(), 1e-9);  // printed in round-trip precision
    EXPECT_NEAR(j.at("v_true_px").get<double>(), truth.y(), 1e-9);
    EXPECT_NEAR(j.at("u_px").get<double>(), truth.x(), 0.05);  // the extractors' budget on a noiseless frame
    EXPECT_NEAR(j.at("v_px").get<double>(), truth.y(), 0.05);
    const double r_px = s.target.disc_radius_m / model.metres_per_px();
    EXPECT_NEAR(j.at("area_px").get<double>(), kPi * r_px * r_px, 0.01 * kPi * r_px * r_px);
    EXPECT_EQ(j.at("reason").get<std::string>(), "");
    // The PNG is the frame a renderer of the same scenario draws here.
    const cv::Mat frame = cv::imread(png, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(frame.empty());
    ASSERT_EQ(frame.type(), CV_8UC1);
    render::SceneRenderer renderer(s.camera, s.target.disc_radius_m, s.seed);
    EXPECT_EQ(cv::norm(frame, renderer.Render(p_WC, 0.3, p_WO), cv::NORM_INF), 0.0);
  }
}

TEST(Snapshot, TargetOutOfViewIsInvalid) {
  const std::string dir = test::FreshDir();
  const AppRun r = Snapshot(dir, "--p_WC 0.2854,0.4022 --p_WO 0.9,0.4 --out " + dir + "/empty.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Json j = io::ParseJson(r.out);
  EXPECT_FALSE(j.at("valid").get<bool>());
  EXPECT_TRUE(j.at("u_px").is_null());  // NaN prints as null
  EXPECT_EQ(j.at("reason").get<std::string>(), "no target in view");
  EXPECT_GT(j.at("u_true_px").get<double>(), 640.0);  // the camera model puts it right of the image
}

TEST(Snapshot, UsageErrorsAreOneLineAndExitCode2) {
  const std::string dir = test::FreshDir();
  const std::string out = " --out " + dir + "/x.png";
  AppRun r = Snapshot(dir, "--p_WC 0.3,0.4" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mrvs_camera: error: snapshot needs --p_WO X,Y (metres in the world plane)\n");
  r = Snapshot(dir, "--p_WC 0.3 --p_WO 0.3,0.4" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mrvs_camera: error: --p_WC 0.3: expected two numbers X,Y\n");
  r = Snapshot(dir, "--p_WC 0.3,0.4 --p_WO 0.3,0.4 --theta north" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mrvs_camera: error: --theta north: expected a number\n");
  r = Snapshot(dir, "--p_WC 0.3,0.4 --p_WO 0.3,0.4 --out frame.jpg");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mrvs_camera: error: --out frame.jpg: the frame is written as PNG, name a .png file\n");
  r = Snapshot(dir, "--p_WC 0.3,0.4 --p_WO 0.3,0.4");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mrvs_camera: error: snapshot needs --out FILE.png (the rendered frame)\n");
  r = Snapshot(dir, "--p_WC 0.3,0.4 --p_WO 0.3,0.4 --out /proc/no/such/dir/x.png");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("mrvs_camera: error: cannot create /proc/no/such/dir/x.png: No such file or directory", 0), 0u)
      << r.err;
}

}  // namespace
}  // namespace mrvs
