#include "mrvs/vision/feature.h"

#include "mrvs/vision/opencv_extractor.h"
#include "mrvs/vision/visp_dot2_extractor.h"

namespace mrvs::vision {

std::unique_ptr<FeatureExtractor> MakeFeatureExtractor(const FeatureParams& feature, const CameraParams& camera) {
  switch (feature.backend) {
    case FeatureBackend::kOpenCv:
      return std::make_unique<OpenCvExtractor>(feature, camera);
    case FeatureBackend::kVispDot2:
      return std::make_unique<VispDot2Extractor>(feature, camera);
  }
  return nullptr;  // unreachable: every backend is handled above
}

}  // namespace mrvs::vision
