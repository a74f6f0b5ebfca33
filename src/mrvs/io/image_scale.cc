#include "mrvs/io/image_scale.h"

#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace mrvs::io {

void AreaDownscale(const cv::Mat& src, cv::Size size, cv::Mat& dst) {
  if (src.type() != CV_8UC1 || src.cols * 2 != size.width * 3 || src.rows * 2 != size.height * 3) {
    cv::resize(src, dst, size, 0, 0, cv::INTER_AREA);
    return;
  }
  dst.create(size, CV_8UC1);
  // Each 3 x 3 block of the source gives a 2 x 2 block: an output pixel covers 1.5 x 1.5 source pixels,
  // weights 1 and 1/2 along each axis, so (4 a + 2 b + 2 d + e) / 9 for the top-left one. Rounded to the
  // nearest (a numerator over 9 is never halfway).
  for (int i = 0; i < size.height / 2; ++i) {
    const uint8_t* r0 = src.ptr<uint8_t>(3 * i);
    const uint8_t* r1 = src.ptr<uint8_t>(3 * i + 1);
    const uint8_t* r2 = src.ptr<uint8_t>(3 * i + 2);
    uint8_t* o0 = dst.ptr<uint8_t>(2 * i);
    uint8_t* o1 = dst.ptr<uint8_t>(2 * i + 1);
    for (int j = 0; j < size.width / 2; ++j) {
      const uint32_t a = r0[3 * j], b = r0[3 * j + 1], c = r0[3 * j + 2];
      const uint32_t d = r1[3 * j], e = r1[3 * j + 1], f = r1[3 * j + 2];
      const uint32_t g = r2[3 * j], h = r2[3 * j + 1], k = r2[3 * j + 2];
      o0[2 * j] = static_cast<uint8_t>((4 * a + 2 * b + 2 * d + e + 4) / 9);
      o0[2 * j + 1] = static_cast<uint8_t>((2 * b + 4 * c + e + 2 * f + 4) / 9);
      o1[2 * j] = static_cast<uint8_t>((2 * d + e + 4 * g + 2 * h + 4) / 9);
      o1[2 * j + 1] = static_cast<uint8_t>((e + 2 * f + 2 * h + 4 * k + 4) / 9);
    }
  }
}

}  // namespace mrvs::io
