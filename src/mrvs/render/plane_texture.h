#pragma once
// The texture of the target plane: a light, low-contrast grey "floor" so that the camera sees a scene and
// not a blank page, yet nothing on it can pass for the dark target (every texel stays inside
// [kPlaneMinLevel, kPlaneMaxLevel], far above the disc's kDiscLevel). It tiles without seams
// (GL_REPEAT): a fine seeded grain, a faint grid of tile joints every 5 cm and a gentle shading.
#include <cstdint>

#include <opencv2/core.hpp>

namespace mrvs::render {

inline constexpr int kPlaneMinLevel = 160;  // grey levels of the plane texture (before light_gain)
inline constexpr int kPlaneMaxLevel = 200;
inline constexpr int kDiscLevel = 40;  // grey level of the target disc (before light_gain)

struct PlaneTexture {
  cv::Mat texels;        // CV_8UC1, square, tiles seamlessly
  double texel_m = 0.0;  // side of one texel on the plane [m]
  double tile_m() const { return texel_m * texels.cols; }
};

/// The plane's texture for a seed (the same seed gives the same bytes).
PlaneTexture MakePlaneTexture(uint64_t seed);

}  // namespace mrvs::render
