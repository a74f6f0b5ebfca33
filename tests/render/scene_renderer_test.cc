// The renderer against independent computations: the GL projection against eq (27), the rendered disc's
// per-pixel coverage against the exact area of a disc over a pixel square, the image effects against their
// definitions, and determinism.
#include "mrvs/render/scene_renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"
#include "mrvs/test/test_util.h"
#include "mrvs/vision/camera_model.h"

namespace mrvs::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector2d kCamera(0.30, 0.40);
const Eigen::Vector2d kFarAway(50.0, 50.0);  // a target position no camera here sees

// Exact area of the intersection of the disc (centre c, radius r) with the square [x0, x0 + 1] x [y0, y0 + 1]:
// the integral over x of the overlap of [y0, y0 + 1] with the disc's chord at x, by the midpoint rule on
// 4000 strips (error below 1e-5 of a pixel for these radii).
double DiscSquareOverlap(const Eigen::Vector2d& c, double r, double x0, double y0) {
  const int n = 4000;
  double area = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = x0 + (i + 0.5) / n;
    const double dx = x - c.x();
    if (std::fabs(dx) >= r) continue;
    const double h = std::sqrt(r * r - dx * dx);
    area += std::max(0.0, std::min(y0 + 1.0, c.y() + h) - std::max(y0, c.y() - h)) / n;
  }
  return area;
}

TEST(GlProjection, MapsCameraPointsToThePixelsOfEq27) {
  vision::CameraParams cam;
  cam.width_px = 800;
  cam.height_px = 500;
  cam.focal_px = 650.0;
  cam.principal_point_px = {390.5, 260.25};  // off-centre on purpose
  const double near_m = 0.3, far_m = 3.0;
  const Eigen::Matrix4d P = GlProjection(cam, near_m, far_m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.5, 0.5), depth(near_m, far_m);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p_C(xy(rng), xy(rng), depth(rng));
    const Eigen::Vector4d clip = P * Eigen::Vector4d(p_C.x(), p_C.y(), p_C.z(), 1.0);
    const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
    // Viewport transform, then the pixel-centre convention u = x_w - 1/2 (camera_model.h).
    const double u = (ndc.x() + 1.0) * 0.5 * cam.width_px - 0.5, v = (ndc.y() + 1.0) * 0.5 * cam.height_px - 0.5;
    const double u_pinhole = cam.principal_point_px[0] + cam.focal_px * p_C.x() / p_C.z();
    const double v_pinhole = cam.principal_point_px[1] + cam.focal_px * p_C.y() / p_C.z();
    EXPECT_NEAR(u, u_pinhole, 1e-9);  // both are double arithmetic on the same numbers
    EXPECT_NEAR(v, v_pinhole, 1e-9);
  }
  auto depth_ndc = [&](double z) {
    const Eigen::Vector4d clip = P * Eigen::Vector4d(0, 0, z, 1);
    return clip.z() / clip.w();
  };
  EXPECT_NEAR(depth_ndc(near_m), -1.0, 1e-12);
  EXPECT_NEAR(depth_ndc(far_m), 1.0, 1e-12);
}

TEST(SceneRenderer, RendersWithoutADisplay) {
  const test::ScopedEnv no_display("DISPLAY", nullptr);  // OSMesa must not need an X server
  vision::CameraParams cam;
  SceneRenderer r(cam, 0.02, 1);
  EXPECT_THAT(r.gl_renderer(), ::testing::HasSubstr("llvmpipe"));
  const cv::Mat& img = r.Render(kCamera, 0.0, kCamera);
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  EXPECT_GT(r.last_render_time_us(), 0.0);
  // The disc at the principal point is dark, the plane around it light.
  EXPECT_EQ(img.at<uint8_t>(240, 320), kDiscLevel);
  EXPECT_GE(img.at<uint8_t>(240, 380), kPlaneMinLevel);
}

TEST(SceneRenderer, PlaneIsALowContrastTexturedScene) {
  vision::CameraParams cam;
  SceneRenderer r(cam, 0.02, 3);
  const cv::Mat& plane = r.Render(kCamera, 0.4, kFarAway);
  double lo, hi;
  cv::minMaxLoc(plane, &lo, &hi);
  EXPECT_GE(lo, kPlaneMinLevel);
  EXPECT_LE(hi, kPlaneMaxLevel);
  cv::Scalar mean, stddev;
  cv::meanStdDev(plane, mean, stddev);
  EXPECT_GT(stddev[0], 2.0);  // a scene, not a blank page
  EXPECT_LT(stddev[0], 8.0);  // and low contrast next to the disc's 140 grey levels

  // The texture tiles without a seam: the step across the wrap (last column to first) is like the step
  // between two inner columns that meet the same way (a grain column next to a joint column).
  const cv::Mat& t = r.texture().texels;
  auto mean_step = [&](int a, int b) {
    cv::Mat d;
    cv::absdiff(t.col(a), t.col(b), d);
    return cv::mean(d)[0];
  };
  EXPECT_NEAR(mean_step(t.cols - 1, 0), mean_step(24, 25), 1.0);  // 1 grey level: grain differences vary by that
}

// The plane's pixels against the texture's bilinear interpolation at each pixel centre, computed here in
// double from the texels: texel (r, c) is the value at world ((c + 1/2) t, (r + 1/2) t) (texel size t,
// GL's texel centres), repeated with the tile. Both image sizes of the shipped scenarios (texels of 1.6 px and
// 3.2 px, magnified: bilinear filtering), the camera turned. What is left is the rounding to 8 bits (1/2 a
// level, a mean of 1/4 over many pixels) and llvmpipe's own precision in the texture coordinates and weights.
// Measured: at most 0.50 and 0.72 levels, a mean of 0.245, with llvmpipe's float filtering (osmesa_library.h
// kGallivmPerf); its 8-bit path, which quantises the weights, gives at most 1.0 and a mean of 0.286, which
// the mean's bound tells apart.
TEST(SceneRenderer, PlaneIsTheTextureFilteredBilinearly) {
  struct Case {
    int width, height;
    double focal_px, theta_rad;
  };
  for (const Case& k : {Case{640, 480, 800.0, 0.37}, Case{960, 720, 1600.0, -1.1}}) {
    vision::CameraParams cam;
    cam.width_px = k.width;
    cam.height_px = k.height;
    cam.focal_px = k.focal_px;
    cam.principal_point_px = {k.width / 2.0, k.height / 2.0};
    SceneRenderer r(cam, 0.02, 11);
    r.Render(kCamera, k.theta_rad, kFarAway);
    const cv::Mat& img = r.clean_image();
    const cv::Mat& tex = r.texture().texels;
    const double t = r.texture().texel_m;
    ASSERT_GE(t / r.camera().metres_per_px(), 1.0);  // magnified: bilinear, no mipmaps
    auto texel = [&](long row, long col) {
      const long n = tex.rows;
      return static_cast<double>(
          tex.at<uint8_t>(static_cast<int>(((row % n) + n) % n), static_cast<int>(((col % n) + n) % n)));
    };
    double max_err = 0.0, sum_err = 0.0;
    for (int v = 0; v < img.rows; ++v) {
      for (int u = 0; u < img.cols; ++u) {
        const Eigen::Vector2d p_W = r.camera().BackProject(kCamera, k.theta_rad, Eigen::Vector2d(u, v));
        const double x = p_W.x() / t - 0.5, y = p_W.y() / t - 0.5;
        const double x0 = std::floor(x), y0 = std::floor(y), a = x - x0, b = y - y0;
        const long c0 = static_cast<long>(x0), r0 = static_cast<long>(y0);
        const double exact = (1 - b) * ((1 - a) * texel(r0, c0) + a * texel(r0, c0 + 1)) +
                             b * ((1 - a) * texel(r0 + 1, c0) + a * texel(r0 + 1, c0 + 1));
        const double err = std::fabs(img.at<uint8_t>(v, u) - exact);
        max_err = std::max(max_err, err);
        sum_err += err;
      }
    }
    SCOPED_TRACE(std::to_string(k.width) + " x " + std::to_string(k.height));
    EXPECT_LE(max_err, 0.8);                           // the rounding's 1/2, and llvmpipe's precision
    EXPECT_LE(sum_err / (img.rows * img.cols), 0.26);  // rounding errors spread over [0, 1/2]: mean 1/4
    std::printf("%d x %d: plane against exact bilinear: max %.3f, mean %.3f levels\n", k.width, k.height, max_err,
                sum_err / (img.rows * img.cols));
  }
}

// Per-pixel coverage of the rendered disc, c = (P - I) / (P - D), from a render with the disc and one of the
// same view without it (P), against the exact disc/pixel overlap.
void CheckCoverage(int supersampling, double theta_rad, const Eigen::Vector2d& offset_m) {
  vision::CameraParams cam;
  cam.supersampling = supersampling;
  const double radius_m = 0.02;
  SceneRenderer r(cam, radius_m, 5);
  const Eigen::Vector2d p_WO = kCamera + offset_m;
  const cv::Mat plane = r.Render(kCamera, theta_rad, kFarAway).clone();
  const cv::Mat img = r.Render(kCamera, theta_rad, p_WO).clone();
  const Eigen::Vector2d c = r.camera().Project(kCamera, theta_rad, p_WO);
  const double r_px = radius_m / r.camera().metres_per_px();

  double sum_c = 0.0, sum_cu = 0.0, sum_cv = 0.0, sum_exact = 0.0, max_err = 0.0, sq_err = 0.0;
  int edge_pixels = 0;
  for (int v = static_cast<int>(c.y() - r_px) - 3; v <= static_cast<int>(c.y() + r_px) + 3; ++v) {
    for (int u = static_cast<int>(c.x() - r_px) - 3; u <= static_cast<int>(c.x() + r_px) + 3; ++u) {
      const double P = plane.at<uint8_t>(v, u), I = img.at<uint8_t>(v, u);
      const double cov = (P - I) / (P - kDiscLevel);
      const double exact = DiscSquareOverlap(c, r_px, u - 0.5, v - 0.5);
      sum_c += cov;
      sum_cu += cov * u;
      sum_cv += cov * v;
      sum_exact += exact;
      const double err = std::fabs(cov - exact);
      max_err = std::max(max_err, err);
      if (exact > 0.0 && exact < 1.0) {
        sq_err += err * err;
        ++edge_pixels;
      }
    }
  }
  SCOPED_TRACE("supersampling " + std::to_string(supersampling) + ", theta " + std::to_string(theta_rad));
  // A regular s x s grid misjudges an edge crossing a pixel by at most half a row of samples, 1 / (2 s);
  // 8-bit rounding of P and I adds 1 / (P - D) < 0.01.
  EXPECT_LE(max_err, 0.5 / supersampling + 0.01);
  EXPECT_LE(std::sqrt(sq_err / edge_pixels), 0.25 / supersampling);  // errors spread over [-1/2s, 1/2s]
  EXPECT_NEAR(sum_exact, kPi * r_px * r_px, 1e-3);                   // the reference itself
  // The errors of the ~130 edge pixels average out. Spread uniformly over +-1/(2s) (stddev 0.29 / s), at
  // about r_px from the centre, they move the centroid by 0.29 / s * sqrt(130 r^2 / 2) / (pi r^2) = 0.046 / s
  // px (r = 16 px) and the area by 0.29 / s * sqrt(130) = 3.3 / s px^2: allow three times that. The centroid
  // is where the camera model puts the target.
  EXPECT_NEAR(sum_c, sum_exact, 3 * 3.3 / supersampling);
  EXPECT_NEAR(sum_cu / sum_c, c.x(), 3 * 0.046 / supersampling);
  EXPECT_NEAR(sum_cv / sum_c, c.y(), 3 * 0.046 / supersampling);
  std::printf("supersampling %d: centroid error (%.4f, %.4f) px, area error %.3f px^2, edge rms %.4f\n", supersampling,
              sum_cu / sum_c - c.x(), sum_cv / sum_c - c.y(), sum_c - sum_exact, std::sqrt(sq_err / edge_pixels));
}

TEST(SceneRenderer, DiscCoverageIsTheExactPixelOverlapUpToSupersampling) {
  CheckCoverage(4, 0.0, {0.0123, -0.0071});
  CheckCoverage(4, 0.9, {-0.1, 0.05});
  CheckCoverage(8, -2.3, {0.13, 0.081});
  CheckCoverage(2, 3.1, {-0.02, -0.11});
}

TEST(SceneRenderer, SameSceneGivesTheSameBytes) {
  vision::CameraParams cam;
  SceneRenderer a(cam, 0.02, 11);
  const Eigen::Vector2d p_WO = kCamera + Eigen::Vector2d(0.05, -0.03);
  const cv::Mat first = a.Render(kCamera, 0.3, p_WO).clone();
  a.Render(kCamera + Eigen::Vector2d(0.01, 0.0), 1.0, p_WO);  // something else in between
  const cv::Mat again = a.Render(kCamera, 0.3, p_WO).clone();
  EXPECT_EQ(cv::norm(first, again, cv::NORM_INF), 0.0);
  // The image is one buffer, rewritten by every frame (no allocation per frame).
  const uint8_t* buffer = a.Render(kCamera, 0.3, p_WO).data;
  EXPECT_EQ(a.Render(kCamera, 0.1, kCamera).data, buffer);
  a.Render(kCamera, 0.3, p_WO);
  SceneRenderer b(cam, 0.02, 11);
  EXPECT_EQ(cv::norm(first, b.Render(kCamera, 0.3, p_WO), cv::NORM_INF), 0.0);
  // Another seed is another floor texture.
  SceneRenderer c(cam, 0.02, 12);
  EXPECT_GT(cv::norm(first, c.Render(kCamera, 0.3, p_WO), cv::NORM_INF), 0.0);
}

// A renderer reset to other arguments renders what a new renderer of them renders, byte for byte: another
// size, intrinsics, depth, supersampling, light gain, noise, blur, disc and seed, and back; the texture
// magnified (bilinear) in one set-up and minified (mipmaps) in the other; the noise restarts at its seed.
TEST(SceneRenderer, ResetIsANewRenderer) {
  vision::CameraParams a;  // 640 x 480, f = 800 px at 1 m: the texture magnified
  a.noise_stddev = 2.0;
  vision::CameraParams b;
  b.width_px = 320;
  b.height_px = 200;
  b.focal_px = 200.0;  // a texel smaller than a pixel: mipmaps
  b.principal_point_px = {150.0, 110.0};
  b.depth_m = 1.3;
  b.supersampling = 2;
  b.light_gain = 0.8;
  b.blur_sigma_px = 1.0;
  b.noise_stddev = 4.0;
  const Eigen::Vector2d p_WO = kCamera + Eigen::Vector2d(0.03, -0.02);
  auto frames = [&](SceneRenderer& r) {
    std::vector<cv::Mat> out;
    for (int i = 0; i < 3; ++i)
      out.push_back(r.Render(kCamera + Eigen::Vector2d(0.002 * i, 0.0), 0.1 * i, p_WO).clone());
    return out;
  };
  auto same = [](const std::vector<cv::Mat>& x, const std::vector<cv::Mat>& y) {
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i)
      if (x[i].size() != y[i].size() || cv::norm(x[i], y[i], cv::NORM_INF) != 0.0) return false;
    return true;
  };
  SceneRenderer fresh_a(a, 0.02, 5);
  const std::vector<cv::Mat> want_a = frames(fresh_a);
  SceneRenderer fresh_b(b, 0.03, 9);
  const std::vector<cv::Mat> want_b = frames(fresh_b);
  ASSERT_FALSE(same(want_a, want_b));
  SceneRenderer r(a, 0.02, 5);
  frames(r);  // frames drawn before the reset (and noise drawn from the generator) change nothing
  r.Reset(b, 0.03, 9);
  EXPECT_TRUE(same(frames(r), want_b));
  r.Reset(a, 0.02, 5);
  EXPECT_TRUE(same(frames(r), want_a));
  r.Reset(a, 0.02, 5);  // the same arguments again: the noise starts again at its seed
  EXPECT_TRUE(same(frames(r), want_a));
  // The seed alone: another texture, uploaded again.
  SceneRenderer fresh_a6(a, 0.02, 6);
  const std::vector<cv::Mat> want_a6 = frames(fresh_a6);
  r.Reset(a, 0.02, 6);
  EXPECT_TRUE(same(frames(r), want_a6));
}

TEST(SceneRenderer, NoiseIsSeededGaussianAndFreshEachFrame) {
  vision::CameraParams cam;
  cam.noise_stddev = 5.0;
  SceneRenderer a(cam, 0.02, 21), b(cam, 0.02, 21);
  const Eigen::Vector2d p_WO = kCamera + Eigen::Vector2d(0.02, 0.01);
  cv::Mat noise[2];
  for (int frame = 0; frame < 2; ++frame) {
    const cv::Mat img = a.Render(kCamera, 0.2, p_WO).clone();
    EXPECT_EQ(cv::norm(img, b.Render(kCamera, 0.2, p_WO), cv::NORM_INF), 0.0);  // same seed, same frames
    cv::Mat diff;
    cv::subtract(img, a.clean_image(), diff, cv::noArray(), CV_64F);
    noise[frame] = diff;
    cv::Scalar mean, stddev;
    cv::meanStdDev(diff, mean, stddev);
    // round(I + n) - I = round(n): variance sigma^2 + 1/12. The sample of 307200 pixels gives the mean to
    // 4 sigma / sqrt(N) = 0.036 and the stddev to 0.5 % (4 / sqrt(2 N)); no pixel saturates at these levels.
    EXPECT_NEAR(mean[0], 0.0, 0.036);
    EXPECT_NEAR(stddev[0], std::sqrt(25.0 + 1.0 / 12.0), 0.005 * 5.0);
  }
  // Successive frames: independent noise (correlation within 4 / sqrt(N) = 0.0072 of 0).
  const double corr = noise[0].dot(noise[1]) / std::sqrt(noise[0].dot(noise[0]) * noise[1].dot(noise[1]));
  EXPECT_NEAR(corr, 0.0, 0.0072);
}

TEST(SceneRenderer, BlurIsAGaussianOfTheRequestedWidth) {
  vision::CameraParams cam;
  cam.blur_sigma_px = 1.5;
  SceneRenderer r(cam, 0.02, 2);
  const Eigen::Vector2d p_WO = kCamera + Eigen::Vector2d(0.031, -0.017);
  const cv::Mat& img = r.Render(kCamera, 0.6, p_WO);
  const cv::Mat& clean = r.clean_image();
  // Direct 2-D convolution with the normalised, truncated (4 sigma) Gaussian, around the disc's edge.
  const double s = cam.blur_sigma_px;
  const int half = static_cast<int>(std::ceil(4 * s));
  const Eigen::Vector2d c = r.camera().Project(kCamera, 0.6, p_WO);
  double max_diff = 0.0;
  for (int v = static_cast<int>(c.y()) - 22; v <= static_cast<int>(c.y()) + 22; ++v) {
    for (int u = static_cast<int>(c.x()) - 22; u <= static_cast<int>(c.x()) + 22; ++u) {
      double acc = 0.0, norm = 0.0;
      for (int dy = -half; dy <= half; ++dy)
        for (int dx = -half; dx <= half; ++dx) {
          const double w = std::exp(-(dx * dx + dy * dy) / (2 * s * s));
          acc += w * clean.at<uint8_t>(v + dy, u + dx);
          norm += w;
        }
      max_diff = std::max(max_diff, std::fabs(acc / norm - img.at<uint8_t>(v, u)));
    }
  }
  // 8-bit rounding of the result (0.5) and the fixed-point kernel of the filter (< 0.5).
  EXPECT_LE(max_diff, 1.0);
}

TEST(SceneRenderer, LightGainScalesTheScene) {
  vision::CameraParams cam;
  SceneRenderer unit(cam, 0.02, 4);
  cam.light_gain = 0.5;
  SceneRenderer dim(cam, 0.02, 4);
  const Eigen::Vector2d p_WO = kCamera + Eigen::Vector2d(-0.04, 0.02);
  cv::Mat ref, half;
  unit.Render(kCamera, 1.2, p_WO).convertTo(ref, CV_64F);
  dim.Render(kCamera, 1.2, p_WO).convertTo(half, CV_64F);
  // Each image rounds 255 * gain * texture: |round(g t) - g round(t)| <= 1/2 + g/2 = 0.75; the rasteriser
  // shades such a simple program in 8-bit fixed point, one more rounding: 1 grey level.
  EXPECT_LE(cv::norm(half, 0.5 * ref, cv::NORM_INF), 1.0);
  const Eigen::Vector2d c = dim.camera().Project(kCamera, 1.2, p_WO);
  EXPECT_EQ(dim.Render(kCamera, 1.2, p_WO)
                .at<uint8_t>(static_cast<int>(std::lround(c.y())), static_cast<int>(std::lround(c.x()))),
            kDiscLevel / 2);
}

}  // namespace
}  // namespace mrvs::render
