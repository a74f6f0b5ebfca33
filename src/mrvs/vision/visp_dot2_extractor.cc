#include "mrvs/vision/visp_dot2_extractor.h"

#include <chrono>
#include <cmath>
#include <list>

#include <opencv2/imgproc.hpp>
#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpImage.h>

#include "mrvs/vision/blob_census.h"

namespace mrvs::vision {

struct VispDot2Extractor::Impl {
  Impl(const FeatureParams& feature, const CameraParams& camera)
      : census(feature, camera), width(camera.width_px), height(camera.height_px) {
    copy.create(height, width, CV_8UC1);
  }

  static void Configure(vpDot2* dot) {
    dot->setGraphics(false);
    dot->setComputeMoments(true);
  }

  BlobCensus census;
  int width, height;
  BlobLevels levels;
  cv::Mat copy;                  // the frame, when it is not stored contiguously
  vpImage<unsigned char> frame;  // shares the pixels of the frame (or of `copy`)
  vpDot2 tracker;
  bool tracking = false;
  int initialisations = 0;
  cv::Mat magnified;
  vpImage<unsigned char> fine_image;
  vpDot2 fine;
};

VispDot2Extractor::VispDot2Extractor(const FeatureParams& feature, const CameraParams& camera)
    : impl_(std::make_unique<Impl>(feature, camera)) {}

VispDot2Extractor::~VispDot2Extractor() = default;

const BlobLevels& VispDot2Extractor::last_levels() const { return impl_->levels; }
int VispDot2Extractor::initialisations() const { return impl_->initialisations; }
bool VispDot2Extractor::tracking() const { return impl_->tracking; }

Feature VispDot2Extractor::Extract(const cv::Mat& gray) {
  const auto start = std::chrono::steady_clock::now();
  auto done = [&](Feature f) {
    f.extract_time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    return f;
  };
  Impl& s = *impl_;
  Feature f;
  const CensusResult& c = s.census.Run(gray);
  s.levels = c.levels;
  if (!c.failure.empty()) {
    s.tracking = false;  // the target is gone, cut or ambiguous: lock on afresh when it is back
    f.reason = c.failure;
    return done(f);
  }

  // The frame as a vpImage without copying its pixels (vpDot2 only reads them).
  const cv::Mat& src = gray.isContinuous() ? gray : (gray.copyTo(s.copy), s.copy);
  s.frame.init(const_cast<unsigned char*>(src.data), static_cast<unsigned int>(s.height),
               static_cast<unsigned int>(s.width), false);

  bool lock = !s.tracking;
  if (s.tracking) {
    try {
      s.tracker.track(s.frame);
      const vpImagePoint cog = s.tracker.getCog();
      const cv::Point p(static_cast<int>(std::lround(cog.get_u())), static_cast<int>(std::lround(cog.get_v())));
      lock = !c.bbox.contains(p);  // it followed something else than the one target in view
    } catch (const vpException&) {
      lock = true;
    }
  }
  if (lock) {
    try {
      s.tracker = vpDot2();
      Impl::Configure(&s.tracker);
      s.tracker.initTracking(s.frame, vpImagePoint(c.seed.y, c.seed.x), 0,
                             static_cast<unsigned int>(c.levels.threshold));
      s.tracking = true;
      ++s.initialisations;
    } catch (const vpException&) {
      s.tracking = false;
      f.reason = "vpDot2 cannot lock on the target";
      return done(f);
    }
  }

  // Sub-pixel centre: vpDot2 on the x4 bilinear magnification of the measurement window. Magnified pixel
  // x_m samples the frame at x = (x_m + 1/2) / k - 1/2 (cv::resize's pixel-centre convention).
  const int k = kDot2Magnification;
  cv::resize(src(c.window), s.magnified, cv::Size(c.window.width * k, c.window.height * k), 0, 0, cv::INTER_LINEAR);
  s.fine_image.init(s.magnified.data, static_cast<unsigned int>(s.magnified.rows),
                    static_cast<unsigned int>(s.magnified.cols), false);
  const double mid = 0.5 * (c.levels.disc_level + c.levels.background_level);  // at the window's centre
  const double seed_u = (c.seed.x - c.window.x + 0.5) * k - 0.5, seed_v = (c.seed.y - c.window.y + 0.5) * k - 0.5;
  try {
    s.fine = vpDot2();
    Impl::Configure(&s.fine);
    s.fine.initTracking(s.fine_image, vpImagePoint(std::round(seed_v), std::round(seed_u)), 0,
                        static_cast<unsigned int>(std::floor(mid)));
  } catch (const vpException&) {
    f.reason = "vpDot2 cannot measure the target";
    return done(f);
  }
  const vpImagePoint cog = s.fine.getCog();
  const double u = c.window.x + (cog.get_u() + 0.5) / k - 0.5, v = c.window.y + (cog.get_v() + 0.5) / k - 0.5;
  // vpDot2's area is that of the polygon through its border pixels' centres; the region's pixel count is,
  // by Pick's theorem, that area plus half the border's length in pixels plus one.
  std::list<unsigned int> chain;
  s.fine.getFreemanChain(chain);
  const double area = (s.fine.getArea() + 0.5 * static_cast<double>(chain.size()) + 1.0) / (k * k);
  // The magnified dot must be the census blob (not, say, a hole that noise opened in it): its centre within
  // a pixel of the blob's contour centroid and its area within -20 % / +25 % of the blob's contour area.
  if (std::hypot(u - c.centroid.x, v - c.centroid.y) > 1.0 ||
      !(area > 0.8 * c.contour_area_px && area < 1.25 * c.contour_area_px + 4.0)) {
    f.reason = "vpDot2 cannot measure the target";
    return done(f);
  }
  f.valid = true;
  f.u_px = u;
  f.v_px = v;
  f.area_px = area;
  return done(f);
}

}  // namespace mrvs::vision
