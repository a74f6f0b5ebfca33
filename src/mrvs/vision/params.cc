#include "mrvs/vision/params.h"

#include <fmt/core.h>

namespace mrvs::vision {

bool CameraParams::IsValid(ParamError* error) const {
  if (!CheckRange(error, "width_px", width_px, 16, 4096) || !CheckRange(error, "height_px", height_px, 16, 4096) ||
      !CheckPositive(error, "focal_px", focal_px))
    return false;
  const auto& pp = principal_point_px;
  if (!(pp[0] >= 0 && pp[0] <= width_px && pp[1] >= 0 && pp[1] <= height_px))
    return Broken(error, "principal_point_px", FormatPair(pp),
                  fmt::format("must lie inside the image [0, {}] x [0, {}]", width_px, height_px));
  return CheckPositive(error, "depth_m", depth_m) && CheckRange(error, "noise_stddev", noise_stddev, 0.0, 64.0) &&
         CheckRange(error, "blur_sigma_px", blur_sigma_px, 0.0, 20.0) &&
         CheckRange(error, "light_gain", light_gain, 0.05, 4.0) &&
         CheckRange(error, "supersampling", supersampling, 1, 8);
}

bool FeatureParams::IsValid(ParamError* error) const {
  if (threshold != -1 && (threshold < 1 || threshold > 254))
    return Broken(error, "threshold", fmt::format("{}", threshold), "must be -1 (Otsu) or a grey level in [1, 254]");
  return CheckNonNegative(error, "min_area_px", min_area_px) &&
         CheckRange(error, "border_margin_px", border_margin_px, 0.0, 100.0) &&
         CheckRange(error, "min_contrast", min_contrast, 1.0, 254.0);
}

}  // namespace mrvs::vision
