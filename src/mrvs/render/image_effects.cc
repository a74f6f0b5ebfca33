#include "mrvs/render/image_effects.h"

#include <opencv2/imgproc.hpp>

#include "mrvs/common/error.h"

namespace mrvs::render {

ImageEffects::ImageEffects(const vision::CameraParams& camera, uint64_t seed)
    : blur_sigma_px_(camera.blur_sigma_px),
      noise_stddev_(camera.noise_stddev),
      rng_(seed * 0xD1B54A32D192ED03ULL + 0x2545F4914F6CDD1DULL) {
  blurred_.create(camera.height_px, camera.width_px, CV_8UC1);
  noise_.create(camera.height_px, camera.width_px, CV_32FC1);
  sum_.create(camera.height_px, camera.width_px, CV_32FC1);
}

void ImageEffects::Apply(const cv::Mat& src, cv::Mat* dst) {
  MRVS_CHECK(src.size() == blurred_.size() && src.type() == CV_8UC1 && dst->size() == src.size() &&
                 dst->type() == CV_8UC1 && src.data != dst->data,
             "image effects: source and destination must be distinct width x height grey images");
  const cv::Mat* stage = &src;
  if (blur_sigma_px_ > 0.0) {
    cv::GaussianBlur(src, blurred_, cv::Size(0, 0), blur_sigma_px_, blur_sigma_px_, cv::BORDER_REPLICATE);
    stage = &blurred_;
  }
  if (noise_stddev_ > 0.0) {
    rng_.fill(noise_, cv::RNG::NORMAL, 0.0, noise_stddev_);
    stage->convertTo(sum_, CV_32F);
    sum_ += noise_;
    sum_.convertTo(*dst, CV_8U);  // rounds to nearest and saturates to [0, 255]
  } else {
    stage->copyTo(*dst);
  }
}

}  // namespace mrvs::render
