#pragma once
// Downscaling an 8-bit grey image by area averaging (each output pixel the mean of the source area it
// covers), as OpenCV's INTER_AREA does, with a fast path for the 3 : 2 ratio of a 960 x 720 camera image
// shown in a 640 x 480 video: OpenCV's general path for a non-integer ratio takes 1.0 ms a frame on one thread, this
// one 0.17 ms, with the same pixels (to within one grey level of OpenCV's float rounding; none differed on uniform
// noise).
#include <opencv2/core.hpp>

namespace mrvs::io {

/// `src` (CV_8UC1) scaled to `size` by area averaging into `dst`.
void AreaDownscale(const cv::Mat& src, cv::Size size, cv::Mat& dst);

}  // namespace mrvs::io
