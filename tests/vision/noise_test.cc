// With Gaussian pixel noise, the spread of each backend's centre against what the noise level predicts
// through the backend's estimator, computed here from the noiseless image:
//  - opencv (grey-level weights w_p = clamp(a_p - n_p / c_p, 0, 1) on the support, c_p = B_f(p) - D):
//    the centroid moves by sum_p dw_p (x_p - x) / M, so Var(u) = sum_p Var(w_p) (x_p - u)^2 / M^2, with
//    Var(w_p) the variance of a clamped normal (exact, from its truncated moments);
//  - visp_dot2 (region inside the mid-level iso-contour of the bilinear interpolation): a noise n moves the
//    contour radially by -n~ / (dI/drho), n~ the bilinear interpolation of the pixel noise, so the centroid
//    moves by (1/A) oint rho^2 cos(phi) drho dphi, a linear function of the pixel noises whose variance is
//    sum_p coef_p^2 sigma^2; plus the region's quantisation on the x4 grid, h^3 / (12 pi r) per axis, h = 1/4.
// Rounding to 8 bits adds 1/12 to the noise variance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "mrvs/render/scene_renderer.h"
#include "mrvs/vision/blob_census.h"
#include "mrvs/vision/camera_model.h"
#include "mrvs/vision/feature.h"
#include "mrvs/vision/opencv_extractor.h"
#include "mrvs/vision/visp_dot2_extractor.h"

namespace mrvs::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDiscRadiusM = 0.02;
constexpr double kNoise = 8.0;  // grey levels
constexpr int kFrames = 300;
const Eigen::Vector2d kCamera(0.2854, 0.4022);

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double phi(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi); }

// Variance of clamp(X, 0, 1) for X ~ N(a, s^2).
double ClampedNormalVariance(double a, double s) {
  const double al = (0.0 - a) / s, be = (1.0 - a) / s;
  const double p_mid = Phi(be) - Phi(al), p_hi = 1.0 - Phi(be);
  const double m1 = a * p_mid + s * (phi(al) - phi(be)) + p_hi;
  const double m2 = (a * a + s * s) * p_mid + s * ((0.0 + a) * phi(al) - (1.0 + a) * phi(be)) + p_hi;
  return std::max(0.0, m2 - m1 * m1);
}

double Bilinear(const cv::Mat& img, double x, double y, std::map<std::pair<int, int>, double>* weights = nullptr) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double tx = x - x0, ty = y - y0;
  const double w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
  const int px[4] = {x0, x0 + 1, x0, x0 + 1}, py[4] = {y0, y0, y0 + 1, y0 + 1};
  double value = 0.0;
  for (int k = 0; k < 4; ++k) {
    value += w[k] * img.at<uint8_t>(py[k], px[k]);
    if (weights) (*weights)[{px[k], py[k]}] += w[k];
  }
  return value;
}

struct Spread {
  double mean_u = 0, mean_v = 0, std_u = 0, std_v = 0;
  std::vector<BlobLevels> levels;  // of every frame
};

Spread Measure(FeatureBackend backend, const Eigen::Vector2d& p_WO, double theta) {
  CameraParams cam;
  cam.noise_stddev = kNoise;
  render::SceneRenderer r(cam, kDiscRadiusM, 8);
  FeatureParams fp;
  fp.backend = backend;
  auto extractor = MakeFeatureExtractor(fp, cam);
  const Eigen::Vector2d truth = r.camera().Project(kCamera, theta, p_WO);
  std::vector<double> du, dv;
  Spread s;
  for (int i = 0; i < kFrames; ++i) {
    const Feature f = extractor->Extract(r.Render(kCamera, theta, p_WO));
    EXPECT_TRUE(f.valid) << f.reason;
    if (!f.valid) continue;
    du.push_back(f.u_px - truth.x());
    dv.push_back(f.v_px - truth.y());
    s.levels.push_back(extractor->last_levels());
  }
  const double n = static_cast<double>(du.size());
  for (size_t i = 0; i < du.size(); ++i) {
    s.mean_u += du[i] / n;
    s.mean_v += dv[i] / n;
  }
  for (size_t i = 0; i < du.size(); ++i) {
    s.std_u += std::pow(du[i] - s.mean_u, 2) / (n - 1);
    s.std_v += std::pow(dv[i] - s.mean_v, 2) / (n - 1);
  }
  s.std_u = std::sqrt(s.std_u);
  s.std_v = std::sqrt(s.std_v);
  return s;
}

class NoiseSpread : public ::testing::TestWithParam<FeatureBackend> {};

TEST_P(NoiseSpread, MatchesThePredictionOfTheNoiseLevel) {
  const double theta = 0.6;
  const Eigen::Vector2d p_WO = kCamera + Eigen::Vector2d(0.041, -0.023);
  const Spread s = Measure(GetParam(), p_WO, theta);
  ASSERT_FALSE(s.levels.empty());

  // The noiseless image of the same view.
  CameraParams cam;
  render::SceneRenderer r(cam, kDiscRadiusM, 8);
  const cv::Mat clean = r.Render(kCamera, theta, p_WO).clone();
  const Eigen::Vector2d c = r.camera().Project(kCamera, theta, p_WO);
  const double r_px = kDiscRadiusM / r.camera().metres_per_px();
  const double sigma = std::sqrt(kNoise * kNoise + 1.0 / 12.0);
  double var_u = 0.0, var_v = 0.0;

  if (GetParam() == FeatureBackend::kOpenCv) {
    // The estimator's support on the noiseless image: the census blob grown by kSupportPx, in its window.
    BlobCensus census(FeatureParams{}, cam);
    const CensusResult& cr = census.Run(clean);
    ASSERT_TRUE(cr.failure.empty()) << cr.failure;
    cv::Mat support;
    cv::dilate(census.mask()(cr.window), support,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * kSupportPx + 1, 2 * kSupportPx + 1)));
    // Per frame (its levels), then averaged over the frames.
    for (const BlobLevels& L : s.levels) {
      // w = clamp(a - n / s, 0, 1) with a = (B_f - I) / (B_f - D), s = B_f - D.
      auto a_of = [&](int x, int y) {
        return (L.Floor(x, y) - clean.at<uint8_t>(y, x)) / (L.Floor(x, y) - L.disc_level);
      };
      double mass = 0.0, vu = 0.0, vv = 0.0;
      for (int y = cr.window.y; y < cr.window.y + cr.window.height; ++y)
        for (int x = cr.window.x; x < cr.window.x + cr.window.width; ++x)
          if (support.at<uint8_t>(y - cr.window.y, x - cr.window.x)) mass += std::clamp(a_of(x, y), 0.0, 1.0);
      for (int y = cr.window.y; y < cr.window.y + cr.window.height; ++y) {
        for (int x = cr.window.x; x < cr.window.x + cr.window.width; ++x) {
          if (!support.at<uint8_t>(y - cr.window.y, x - cr.window.x)) continue;
          const double scale = L.Floor(x, y) - L.disc_level;
          const double v = ClampedNormalVariance(a_of(x, y), sigma / scale);
          vu += v * std::pow(x - c.x(), 2) / (mass * mass);
          vv += v * std::pow(y - c.y(), 2) / (mass * mass);
        }
      }
      var_u += vu / s.levels.size();
      var_v += vv / s.levels.size();
    }
  } else {
    double level = 0.0;  // vpDot2's grey range ends at the mid-level, floor((D + B) / 2), averaged over frames
    for (const BlobLevels& L : s.levels)
      level += std::floor(0.5 * (L.disc_level + L.background_level)) / s.levels.size();
    std::map<std::pair<int, int>, double> coef_u, coef_v;
    const int steps = 4000;
    const double dphi = 2.0 * kPi / steps, area = kPi * r_px * r_px;
    for (int i = 0; i < steps; ++i) {
      const double a = (i + 0.5) * dphi, ca = std::cos(a), sa = std::sin(a);
      auto along = [&](double rho) { return Bilinear(clean, c.x() + rho * ca, c.y() + rho * sa) - level; };
      double lo = r_px - 3.0, hi = r_px + 3.0;  // dark inside, light outside
      for (int it = 0; it < 50; ++it) {         // bisection for the level crossing
        const double mid = 0.5 * (lo + hi);
        if (along(mid) < 0.0) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      const double rho = 0.5 * (lo + hi);
      const double slope = (along(rho + 0.01) - along(rho - 0.01)) / 0.02;
      std::map<std::pair<int, int>, double> w;
      Bilinear(clean, c.x() + rho * ca, c.y() + rho * sa, &w);
      for (const auto& [p, b] : w) {
        coef_u[p] += -rho * rho * ca * b / slope * dphi / area;
        coef_v[p] += -rho * rho * sa * b / slope * dphi / area;
      }
    }
    for (const auto& [p, k] : coef_u) var_u += k * k * sigma * sigma;
    for (const auto& [p, k] : coef_v) var_v += k * k * sigma * sigma;
    const double h = 1.0 / kDot2Magnification;
    var_u += h * h * h / (12.0 * kPi * r_px);
    var_v += h * h * h / (12.0 * kPi * r_px);
  }
  const double pred_u = std::sqrt(var_u), pred_v = std::sqrt(var_v);
  std::printf("%s, noise %.0f: std (%.4f, %.4f) px, predicted (%.4f, %.4f) px, mean error (%.4f, %.4f) px\n",
              GetParam() == FeatureBackend::kOpenCv ? "opencv" : "visp_dot2", kNoise, s.std_u, s.std_v, pred_u, pred_v,
              s.mean_u, s.mean_v);
  // A sample stddev of 300 frames is known to 1 / sqrt(2 * 300) = 4 %; the model neglects the frame-to-frame
  // change of the levels and of the window: 20 %.
  EXPECT_NEAR(s.std_u / pred_u, 1.0, 0.2);
  EXPECT_NEAR(s.std_v / pred_v, 1.0, 0.2);
  // The mean stays within the noiseless budget plus 4 standard errors.
  EXPECT_LE(std::fabs(s.mean_u), 0.05 + 4 * pred_u / std::sqrt(kFrames));
  EXPECT_LE(std::fabs(s.mean_v), 0.05 + 4 * pred_v / std::sqrt(kFrames));
}

INSTANTIATE_TEST_SUITE_P(Backends, NoiseSpread, ::testing::Values(FeatureBackend::kOpenCv, FeatureBackend::kVispDot2),
                         [](const auto& info) {
                           return info.param == FeatureBackend::kOpenCv ? "opencv" : "visp_dot2";
                         });

}  // namespace
}  // namespace mrvs::vision
