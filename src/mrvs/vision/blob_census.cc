#include "mrvs/vision/blob_census.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"

namespace mrvs::vision {

namespace {

// Quantile of a histogram: the smallest level whose cumulative count reaches q of the total.
double HistogramQuantile(const std::array<int, 256>& h, int total, double q) {
  const double want = q * total;
  int cum = 0;
  for (int i = 0; i < 256; ++i) {
    cum += h[i];
    if (cum >= want && cum > 0) return i;
  }
  return 255;
}

}  // namespace

void CheckImage(const cv::Mat& gray8u, int width, int height) {
  if (gray8u.type() != CV_8UC1 || gray8u.cols != width || gray8u.rows != height)
    throw RunError(fmt::format("feature extraction: expected a {} x {} 8-bit grey image, got {} x {} of OpenCV type {}",
                               width, height, gray8u.cols, gray8u.rows, gray8u.type()));
}

int OtsuThreshold(const std::array<double, 256>& histogram) {
  double total = 0.0, sum = 0.0;
  for (int i = 0; i < 256; ++i) {
    total += histogram[i];
    sum += i * histogram[i];
  }
  double w0 = 0.0, sum0 = 0.0, best = -1.0;
  int best_t = -1;
  for (int t = 0; t < 255; ++t) {
    w0 += histogram[t];
    sum0 += t * histogram[t];
    const double w1 = total - w0;
    if (w0 <= 0.0 || w1 <= 0.0) continue;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_t = t;
    }
  }
  return best_t;
}

BlobCensus::BlobCensus(const FeatureParams& feature, const CameraParams& camera)
    : params_(feature), width_(camera.width_px), height_(camera.height_px) {
  mask_.create(height_, width_, CV_8UC1);
  half_.create(height_ / 2, width_ / 2, CV_8UC1);
  quarter_.create(height_ / 4, width_ / 4, CV_8UC1);
}

int BlobCensus::Threshold(const cv::Mat& gray, double* separation_out) {
  // Two exact 2 x 2 averagings.
  cv::resize(gray, half_, half_.size(), 0, 0, cv::INTER_AREA);
  cv::resize(half_, quarter_, quarter_.size(), 0, 0, cv::INTER_AREA);
  std::array<double, 256> hist{};
  for (int y = 0; y < quarter_.rows; ++y) {
    const uint8_t* p = quarter_.ptr<uint8_t>(y);
    for (int x = 0; x < quarter_.cols; ++x) ++hist[p[x]];
  }
  // Mean grey levels of the classes I <= t and I > t, and their separation.
  auto separation = [&](int t) {
    double n0 = 0, s0 = 0, n1 = 0, s1 = 0;
    for (int i = 0; i < 256; ++i) {
      if (i <= t) {
        n0 += hist[i];
        s0 += i * hist[i];
      } else {
        n1 += hist[i];
        s1 += i * hist[i];
      }
    }
    return (t < 0 || n0 <= 0 || n1 <= 0) ? 0.0 : s1 / n1 - s0 / n0;
  };
  int T = params_.threshold;
  if (T < 0) {
    T = OtsuThreshold(hist);
    if (separation(T) < params_.min_contrast) {
      // Otsu split the plane: a target of a few pixels' radius weighs too little in the histogram. Fall
      // back to the mid-level between the plane (the median) and the darkest block, when they differ by
      // twice the minimum contrast (a plane's texture and noise, averaged over 4 x 4, do not).
      double count = 0, total = 0;
      for (double h : hist) total += h;
      int lowest = 0, median = 0;
      while (hist[lowest] == 0) ++lowest;
      for (median = 0; median < 255 && (count += hist[median]) < 0.5 * total; ++median) {
      }
      T = (median - lowest >= 2.0 * params_.min_contrast) ? (median + lowest) / 2 : -1;
    }
  }
  *separation_out = separation(T);
  return T;
}

const std::vector<cv::Point>* BlobCensus::FindBlob(const cv::Mat& gray, int T) {
  CensusResult& r = result_;
  cv::threshold(gray, mask_, T, 255, cv::THRESH_BINARY_INV);  // I <= T -> 255
  cv::findContours(mask_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  int blobs = 0;
  const std::vector<cv::Point>* target = nullptr;
  for (const auto& c : contours_) {
    const double area = cv::contourArea(c);
    if (area < params_.min_area_px) continue;
    ++blobs;
    if (target == nullptr) {
      target = &c;
      r.contour_area_px = area;
    }
  }
  if (blobs == 0) r.failure = "no target in view";
  if (blobs > 1) r.failure = fmt::format("{} dark blobs in view", blobs);
  return blobs == 1 ? target : nullptr;
}

bool BlobCensus::PlaceWindow(const std::vector<cv::Point>& target) {
  CensusResult& r = result_;
  r.bbox = cv::boundingRect(target);
  const double margin = std::max(params_.border_margin_px, static_cast<double>(kRingPx));
  const int clearance =
      std::min({r.bbox.x, r.bbox.y, width_ - (r.bbox.x + r.bbox.width), height_ - (r.bbox.y + r.bbox.height)});
  if (clearance < margin) {
    r.failure = "target touches the image border";
    return false;
  }
  r.window = cv::Rect(r.bbox.x - kRingPx, r.bbox.y - kRingPx, r.bbox.width + 2 * kRingPx, r.bbox.height + 2 * kRingPx);
  const cv::Moments m = cv::moments(target);
  r.centroid = cv::Point2d(m.m10 / m.m00, m.m01 / m.m00);
  r.seed = cv::Point(static_cast<int>(std::lround(r.centroid.x)), static_cast<int>(std::lround(r.centroid.y)));
  if (!r.bbox.contains(r.seed) || mask_.at<uint8_t>(r.seed) == 0) r.seed = target.front();
  return true;
}

void BlobCensus::FitLevels(const cv::Mat& gray, int T) {
  CensusResult& r = result_;
  std::array<int, 256> disc{};
  int n_disc = 0;
  ring_.clear();
  const cv::Rect inner(r.window.x + kRingWidthPx, r.window.y + kRingWidthPx, r.window.width - 2 * kRingWidthPx,
                       r.window.height - 2 * kRingWidthPx);
  for (int y = r.window.y; y < r.window.y + r.window.height; ++y) {
    const uint8_t* p = gray.ptr<uint8_t>(y);
    for (int x = r.window.x; x < r.window.x + r.window.width; ++x) {
      if (!inner.contains(cv::Point(x, y))) {
        ring_.emplace_back(x, y, p[x]);
      } else if (r.bbox.contains(cv::Point(x, y)) && p[x] <= T) {
        ++disc[p[x]];
        ++n_disc;
      }
    }
  }
  BlobLevels& L = r.levels;
  L.disc_level = HistogramQuantile(disc, n_disc, 0.5);
  L.centre_u = r.window.x + 0.5 * (r.window.width - 1);
  L.centre_v = r.window.y + 0.5 * (r.window.height - 1);
  // Least-squares ramp through the ring, then again through its inliers.
  auto fit = [&](double max_residual) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const cv::Point3d& q : ring_) {
      const Eigen::Vector3d row(1.0, q.x - L.centre_u, q.y - L.centre_v);
      if (std::isfinite(max_residual) && std::fabs(q.z - L.Background(q.x, q.y)) > max_residual) continue;
      A += row * row.transpose();
      b += row * q.z;
    }
    const Eigen::Vector3d x = A.ldlt().solve(b);
    L.background_level = x[0];
    L.slope_u = x[1];
    L.slope_v = x[2];
  };
  fit(std::numeric_limits<double>::infinity());
  residuals_.clear();
  for (const cv::Point3d& q : ring_) residuals_.push_back(std::fabs(q.z - L.Background(q.x, q.y)));
  std::nth_element(residuals_.begin(), residuals_.begin() + residuals_.size() / 2, residuals_.end());
  const double robust_sigma = 1.4826 * residuals_[residuals_.size() / 2];  // from the median absolute residual
  fit(std::max(2.5 * robust_sigma, 1.0));
  residuals_.clear();
  for (const cv::Point3d& q : ring_) residuals_.push_back(q.z - L.Background(q.x, q.y));
  std::nth_element(residuals_.begin(), residuals_.begin() + residuals_.size() / 20, residuals_.end());
  L.floor_offset = std::min(0.0, residuals_[residuals_.size() / 20]);
}

const CensusResult& BlobCensus::Run(const cv::Mat& gray) {
  CheckImage(gray, width_, height_);
  CensusResult& r = result_;
  r = CensusResult{};
  double separation = 0;
  const int T = Threshold(gray, &separation);
  r.levels.threshold = T;
  if (separation < params_.min_contrast) {
    r.failure = "no target in view";
    return r;
  }
  const std::vector<cv::Point>* target = FindBlob(gray, T);
  if (!target || !PlaceWindow(*target)) return r;
  FitLevels(gray, T);
  const BlobLevels& L = r.levels;
  double lowest = L.Floor(r.window.x, r.window.y);
  for (const auto& corner : {cv::Point(r.window.br().x - 1, r.window.y), cv::Point(r.window.x, r.window.br().y - 1),
                             cv::Point(r.window.br().x - 1, r.window.br().y - 1)})
    lowest = std::min(lowest, L.Floor(corner.x, corner.y));
  if (lowest - L.disc_level < params_.min_contrast) r.failure = "target contrast too low";
  return r;
}

}  // namespace mrvs::vision
