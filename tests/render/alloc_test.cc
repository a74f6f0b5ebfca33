// What SceneRenderer::Render() allocates once constructed, every heap allocation of the process counted
// (mrvs/test/alloc_counter.h), OSMesa's and llvmpipe's threads included. The renderer's own buffers (the
// images, the vertices, the read-back) are made in its constructor, so no frame allocates an image. What
// is left belongs to the libraries underneath: llvmpipe bins each frame's scene in blocks of 64 KiB that it
// frees after the frame (4 per frame at 640 x 480 with Debian 12's Mesa), and OpenCV's Gaussian blur
// builds its filter on every call.
#include <gtest/gtest.h>

#include "mrvs/render/scene_renderer.h"
#include "mrvs/test/alloc_counter.h"

namespace mrvs::render {
namespace {

TEST(RenderFrame, AllocatesNoImage) {
  for (double noise : {0.0, 4.0}) {
    SCOPED_TRACE("noise " + std::to_string(noise));
    vision::CameraParams camera;  // 640 x 480
    camera.noise_stddev = noise;
    camera.blur_sigma_px = noise > 0 ? 0.8 : 0.0;
    SceneRenderer renderer(camera, 0.02, 7);
    const Eigen::Vector2d p_WC(0.3, 0.4);
    const uint8_t* image = renderer.Render(p_WC, 0.1, p_WC).data;
    long sum = 0;
    const uint8_t* last = nullptr;
    const test::AllocationStats a = test::AllocationStatsDuring([&] {
      for (int i = 0; i < 20; ++i) {
        const Eigen::Vector2d p_WO = p_WC + Eigen::Vector2d(0.001 * i, -0.0005 * i);
        const cv::Mat& frame = renderer.Render(p_WC, 0.1 + 0.01 * i, p_WO);
        sum += frame.at<uint8_t>(240, 320);
        last = frame.data;
      }
    });
    EXPECT_GT(sum, 0);
    EXPECT_EQ(last, image) << "the frame is not the renderer's own buffer";
    const long image_bytes = static_cast<long>(camera.width_px) * camera.height_px;
    EXPECT_LT(a.largest_bytes, image_bytes) << "a frame allocated an image-sized buffer";
    // The libraries' share (llvmpipe's scene blocks, and with the blur OpenCV's filter) is recorded, not
    // bounded: it is theirs, and it differs between builds (7 blocks per frame under AddressSanitizer).
    ::testing::Test::RecordProperty(noise > 0 ? "allocations_with_effects" : "allocations", static_cast<int>(a.count));
  }
}

}  // namespace
}  // namespace mrvs::render
