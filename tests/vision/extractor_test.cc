// Both feature backends on rendered images: the extracted centre against the camera model's projection
// (eq 27), the invalid cases (absent, cut by the border, two blobs), vpDot2's re-initialisation, and the
// workspace error recovered through iota^-1(theta).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"
#include "mrvs/render/scene_renderer.h"
#include "mrvs/vision/camera_model.h"
#include "mrvs/vision/feature.h"
#include "mrvs/vision/visp_dot2_extractor.h"

namespace mrvs::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDiscRadiusM = 0.02;  // 16 px at f / z = 800 px/m
constexpr double kCentreTolPx = 0.05;  // the accuracy the extractors promise on a noiseless image
const Eigen::Vector2d kCamera(0.2854, 0.4022);

FeatureParams Backend(FeatureBackend b) {
  FeatureParams p;
  p.backend = b;
  return p;
}

std::string Name(FeatureBackend b) { return b == FeatureBackend::kOpenCv ? "opencv" : "visp_dot2"; }

class Extractors : public ::testing::TestWithParam<FeatureBackend> {
 protected:
  Extractors() : renderer_(camera_, kDiscRadiusM, 1), model_(camera_) {}
  // The target placed so that the camera model puts it at pixel uv.
  Eigen::Vector2d TargetAt(const Eigen::Vector2d& uv, double theta) const {
    return model_.BackProject(kCamera, theta, uv);
  }
  CameraParams camera_;
  render::SceneRenderer renderer_;
  CameraModel model_;
};

TEST_P(Extractors, CentreMatchesTheProjectionAcrossTheImage) {
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), camera_);
  double max_err = 0.0, sq = 0.0, area_err = 0.0;
  int n = 0;
  const double r_px = kDiscRadiusM / model_.metres_per_px();
  for (double theta : {0.0, 0.7, -2.1, kPi}) {
    for (int iu = 0; iu < 7; ++iu) {
      for (int iv = 0; iv < 5; ++iv) {
        // From 24 px off the edges (disc, ring and margin fit) across the image, at varied sub-pixel phases.
        const Eigen::Vector2d uv(24.0 + iu * (592.0 / 6) + 0.137 * iv, 24.0 + iv * (432.0 / 4) + 0.291 * iu);
        const Eigen::Vector2d p_WO = TargetAt(uv, theta);
        const Feature f = extractor->Extract(renderer_.Render(kCamera, theta, p_WO));
        const Eigen::Vector2d truth = model_.Project(kCamera, theta, p_WO);
        ASSERT_TRUE(f.valid) << f.reason << " at " << uv.transpose();
        const double e = std::max(std::fabs(f.u_px - truth.x()), std::fabs(f.v_px - truth.y()));
        EXPECT_LE(e, kCentreTolPx) << "at " << uv.transpose() << ", theta " << theta;
        max_err = std::max(max_err, e);
        sq += std::pow(f.u_px - truth.x(), 2) + std::pow(f.v_px - truth.y(), 2);
        area_err = std::max(area_err, std::fabs(f.area_px / (kPi * r_px * r_px) - 1.0));
        EXPECT_GT(f.extract_time_us, 0.0);
        ++n;
      }
    }
  }
  std::printf("%s: %d poses, max |error| %.4f px, rms %.4f px, max area error %.2f %%\n", Name(GetParam()).c_str(), n,
              max_err, std::sqrt(sq / (2 * n)), 100 * area_err);
  // The area is the disc's, pi r^2 in square pixels: to 1 % (the edge's sub-pixel quantisation).
  EXPECT_LE(area_err, 0.01);
}

// Max and rms centre error over a grid of poses across the image, for a camera with image effects.
struct GridError {
  double max_px = 0.0, rms_px = 0.0;
};
GridError OverGrid(const CameraParams& cam, FeatureBackend backend, const std::vector<double>& thetas) {
  render::SceneRenderer r(cam, kDiscRadiusM, 2);
  const CameraModel model(cam);
  auto extractor = MakeFeatureExtractor(Backend(backend), cam);
  GridError g;
  int n = 0;
  for (double theta : thetas) {
    for (int iu = 0; iu < 7; ++iu) {
      for (int iv = 0; iv < 5; ++iv) {
        const Eigen::Vector2d uv(26.0 + iu * (588.0 / 6) + 0.173 * iv, 26.0 + iv * (428.0 / 4) + 0.311 * iu);
        const Feature f = extractor->Extract(r.Render(kCamera, theta, model.BackProject(kCamera, theta, uv)));
        EXPECT_TRUE(f.valid) << f.reason << " at " << uv.transpose();
        if (!f.valid) continue;
        g.max_px = std::max({g.max_px, std::fabs(f.u_px - uv.x()), std::fabs(f.v_px - uv.y())});
        g.rms_px += std::pow(f.u_px - uv.x(), 2) + std::pow(f.v_px - uv.y(), 2);
        ++n;
      }
    }
  }
  g.rms_px = std::sqrt(g.rms_px / (2 * n));
  return g;
}

TEST_P(Extractors, LightingDoesNotMoveTheCentre) {
  for (double gain : {0.5, 1.4}) {
    CameraParams cam = camera_;
    cam.light_gain = gain;
    const GridError g = OverGrid(cam, GetParam(), {0.4});
    std::printf("%s, light_gain %.1f: max |error| %.4f px, rms %.4f px\n", Name(GetParam()).c_str(), gain, g.max_px,
                g.rms_px);
    EXPECT_LE(g.max_px, kCentreTolPx) << "gain " << gain;  // a uniform gain scales D and B alike
  }
}

TEST_P(Extractors, BlurKeepsTheCentreWithinAWiderBudget) {
  CameraParams cam = camera_;
  cam.blur_sigma_px = 1.2;
  const GridError g = OverGrid(cam, GetParam(), {0.4, -1.3});
  std::printf("%s, blur_sigma_px 1.2: max |error| %.4f px, rms %.4f px\n", Name(GetParam()).c_str(), g.max_px,
              g.rms_px);
  // A symmetric blur leaves the disc's centroid in place, but spreads its edge over about 4 px of textured
  // plane instead of 1, and the texture's pull on the edge grows with the edge's width: budget 0.08 px.
  EXPECT_LE(g.max_px, 0.08);
  EXPECT_LE(g.rms_px, 0.03);
}

TEST_P(Extractors, InverseTransformRecoversTheWorkspaceError) {
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), camera_);
  double worst_m = 0.0;
  for (double theta : {0.3, 1.9, -0.8}) {
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(0.031, -0.027), Eigen::Vector2d(-0.12, 0.07)}) {
      const Eigen::Vector2d p_WO = kCamera + d;
      const Feature f = extractor->Extract(renderer_.Render(kCamera, theta, p_WO));
      ASSERT_TRUE(f.valid) << f.reason;
      const Eigen::Vector2d e = model_.WorkspaceError(Eigen::Vector2d(f.u_px, f.v_px), theta);
      // The centre's 0.05 px, times z / f = 1.25 mm/px, on each axis of the rotated image: 0.0625 mm * sqrt 2.
      EXPECT_LE((e - d).norm(), kCentreTolPx * std::sqrt(2.0) * model_.metres_per_px()) << "theta " << theta;
      worst_m = std::max(worst_m, (e - d).norm());
    }
  }
  std::printf("%s: workspace error recovered to %.1f um (worst of 6 poses)\n", Name(GetParam()).c_str(), 1e6 * worst_m);
}

TEST_P(Extractors, AbsentTargetIsInvalid) {
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), camera_);
  const Feature f = extractor->Extract(renderer_.Render(kCamera, 0.2, kCamera + Eigen::Vector2d(3.0, 0.0)));
  EXPECT_FALSE(f.valid);
  EXPECT_EQ(f.reason, "no target in view");
  EXPECT_TRUE(std::isnan(f.u_px));
  EXPECT_EQ(f.area_px, 0.0);
}

TEST_P(Extractors, AbsentTargetIsInvalidInHeavyNoise) {
  CameraParams cam = camera_;
  cam.noise_stddev = 32.0;
  render::SceneRenderer r(cam, kDiscRadiusM, 4);
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), cam);
  for (int i = 0; i < 10; ++i) {
    const Feature f = extractor->Extract(r.Render(kCamera + Eigen::Vector2d(0.01 * i, 0.0), 0.3 * i, {5.0, 5.0}));
    EXPECT_FALSE(f.valid);
    EXPECT_EQ(f.reason, "no target in view");
  }
}

TEST_P(Extractors, SmallTargetIsFoundWithTheDefaultThreshold) {
  // A 6 px disc covers 0.04 % of the image: too little for Otsu's threshold, found by its fallback.
  render::SceneRenderer r(camera_, 0.0075, 6);
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), camera_);
  for (const auto& uv : {Eigen::Vector2d(90.3, 70.6), Eigen::Vector2d(333.1, 251.8), Eigen::Vector2d(560.7, 410.2)}) {
    const Feature f = extractor->Extract(r.Render(kCamera, 1.1, TargetAt(uv, 1.1)));
    ASSERT_TRUE(f.valid) << f.reason;
    // The texture's pull on the edge weighs against a smaller disc: the error grows about as r^-1/2, from
    // 0.027 px at 16 px to 0.045 px at 6 px.
    EXPECT_NEAR(f.u_px, uv.x(), 0.06);
    EXPECT_NEAR(f.v_px, uv.y(), 0.06);
  }
}

TEST_P(Extractors, TargetLeavingTheImageIsNeverAWrongCentre) {
  // The disc slides out across each edge in 0.25 px steps: every valid answer is accurate, and the answer
  // is invalid ("target touches the image border") from before the disc reaches the edge.
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), camera_);
  const double r_px = kDiscRadiusM / model_.metres_per_px();
  struct Edge {
    Eigen::Vector2d start, step;
  };
  const Edge edges[] = {{{60.3, 200.7}, {-0.25, 0.0}},
                        {{580.6, 300.2}, {0.25, 0.0}},
                        {{250.4, 60.9}, {0.0, -0.25}},
                        {{400.1, 420.5}, {0.0, 0.25}}};
  for (const Edge& edge : edges) {
    int valid = 0, invalid = 0;
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector2d uv = edge.start + i * edge.step;
      const Feature f = extractor->Extract(renderer_.Render(kCamera, 0.0, TargetAt(uv, 0.0)));
      // Distance from the disc's edge to the image's outer boundary (pixel edges at -0.5 and W - 0.5).
      const double clear =
          std::min({uv.x() + 0.5, camera_.width_px - 0.5 - uv.x(), uv.y() + 0.5, camera_.height_px - 0.5 - uv.y()}) -
          r_px;
      if (f.valid) {
        ++valid;
        EXPECT_NEAR(f.u_px, uv.x(), kCentreTolPx) << "clearance " << clear;
        EXPECT_NEAR(f.v_px, uv.y(), kCentreTolPx) << "clearance " << clear;
        EXPECT_GT(clear, 0.0);
      } else {
        ++invalid;
        EXPECT_TRUE(f.reason == "target touches the image border" || f.reason == "no target in view") << f.reason;
        if (clear > -r_px) {
          EXPECT_EQ(f.reason, "target touches the image border") << "clearance " << clear;
        }
      }
      if (clear < 0.0) {
        EXPECT_FALSE(f.valid) << "a cut disc must be invalid, clearance " << clear;
      }
    }
    EXPECT_GT(valid, 20);
    EXPECT_GT(invalid, 20);
  }
}

TEST_P(Extractors, TwoBlobsAreInvalid) {
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), camera_);
  // Two discs on the plane: the darker of two renders of the same view, one per disc.
  const cv::Mat a = renderer_.Render(kCamera, 0.5, TargetAt({200.2, 240.7}, 0.5)).clone();
  const cv::Mat b = renderer_.Render(kCamera, 0.5, TargetAt({420.6, 180.3}, 0.5)).clone();
  cv::Mat both;
  cv::min(a, b, both);
  const Feature f = extractor->Extract(both);
  EXPECT_FALSE(f.valid);
  EXPECT_EQ(f.reason, "2 dark blobs in view");
  // And after it, one disc again is measured.
  const Feature g = extractor->Extract(a);
  EXPECT_TRUE(g.valid) << g.reason;
  EXPECT_NEAR(g.u_px, 200.2, kCentreTolPx);
}

TEST_P(Extractors, RejectsAnImageOfTheWrongSize) {
  auto extractor = MakeFeatureExtractor(Backend(GetParam()), camera_);
  cv::Mat small(100, 120, CV_8UC1, cv::Scalar(180));
  try {
    extractor->Extract(small);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_STREQ(e.what(), "feature extraction: expected a 640 x 480 8-bit grey image, got 120 x 100 of OpenCV type 0");
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Extractors, ::testing::Values(FeatureBackend::kOpenCv, FeatureBackend::kVispDot2),
                         [](const auto& info) { return Name(info.param); });

TEST(VispDot2, TracksThenReinitialisesAfterLosingTheTarget) {
  CameraParams cam;
  render::SceneRenderer r(cam, kDiscRadiusM, 3);
  const CameraModel model(cam);
  VispDot2Extractor dot(Backend(FeatureBackend::kVispDot2), cam);
  EXPECT_FALSE(dot.tracking());
  // In view, moving 1.5 px a frame: one initialisation, then tracking.
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d uv(200.0 + 1.5 * i, 240.0 + 0.7 * i);
    const Feature f = dot.Extract(r.Render(kCamera, 0.1, model.BackProject(kCamera, 0.1, uv)));
    ASSERT_TRUE(f.valid) << f.reason;
    EXPECT_NEAR(f.u_px, uv.x(), kCentreTolPx);
  }
  EXPECT_EQ(dot.initialisations(), 1);
  EXPECT_TRUE(dot.tracking());
  // Gone: invalid, the track is dropped.
  const Feature gone = dot.Extract(r.Render(kCamera, 0.1, kCamera + Eigen::Vector2d(5.0, 5.0)));
  EXPECT_FALSE(gone.valid);
  EXPECT_EQ(gone.reason, "no target in view");
  EXPECT_FALSE(dot.tracking());
  // Back elsewhere: re-initialised, and accurate again.
  const Eigen::Vector2d uv(480.3, 120.6);
  const Feature back = dot.Extract(r.Render(kCamera, 0.1, model.BackProject(kCamera, 0.1, uv)));
  ASSERT_TRUE(back.valid) << back.reason;
  EXPECT_EQ(dot.initialisations(), 2);
  EXPECT_NEAR(back.u_px, uv.x(), kCentreTolPx);
  EXPECT_NEAR(back.v_px, uv.y(), kCentreTolPx);
  // A jump too far for the tracker's search (still one target in view): re-initialised on the census blob.
  const Eigen::Vector2d far(90.2, 400.4);
  const Feature jumped = dot.Extract(r.Render(kCamera, 0.1, model.BackProject(kCamera, 0.1, far)));
  ASSERT_TRUE(jumped.valid) << jumped.reason;
  EXPECT_EQ(dot.initialisations(), 3);
  EXPECT_NEAR(jumped.u_px, far.x(), kCentreTolPx);
  EXPECT_NEAR(jumped.v_px, far.y(), kCentreTolPx);
}

}  // namespace
}  // namespace mrvs::vision
