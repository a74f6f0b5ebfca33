#pragma once
// The scenario's image effects after rasterisation, in the order a camera applies them: optical blur
// (Gaussian, blur_sigma_px), then sensor noise (additive Gaussian, noise_stddev grey levels, rounded and
// saturated to 8 bits). The lighting change (light_gain) scales the scene's radiance and is applied while
// shading (scene_renderer.cc). The noise is drawn from a generator seeded once: the n-th frame of two
// renderers with the same seed carries the same noise, and successive frames carry independent noise.
// Buffers are allocated once in the constructor.
#include <cstdint>

#include <opencv2/core.hpp>

#include "mrvs/vision/params.h"

namespace mrvs::render {

class ImageEffects {
 public:
  ImageEffects(const vision::CameraParams& camera, uint64_t seed);

  /// Applies blur and noise to `src` (CV_8UC1, width x height) into `dst` (same size, preallocated);
  /// a plain copy when no effect is set. `src` and `dst` must differ.
  void Apply(const cv::Mat& src, cv::Mat* dst);

  bool active() const { return blur_sigma_px_ > 0.0 || noise_stddev_ > 0.0; }

 private:
  double blur_sigma_px_;
  double noise_stddev_;
  cv::RNG rng_;
  cv::Mat blurred_;  // CV_8UC1
  cv::Mat noise_;    // CV_32FC1
  cv::Mat sum_;      // CV_32FC1
};

}  // namespace mrvs::render
