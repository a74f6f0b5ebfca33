// Robustness of both feature backends to pixel noise: for each noise level, 200 random poses across the
// image; prints how many frames are valid, the rms centre error of the valid ones, how many of those are
// more than 0.5 px off (a wrong centre), and the reasons of the invalid ones. Not a test: a survey.
//   build/<dir>/bench/vision_noise_survey
#include <cmath>
#include <map>
#include <random>
#include <string>

#include <fmt/core.h>

#include "mrvs/render/scene_renderer.h"
#include "mrvs/vision/camera_model.h"
#include "mrvs/vision/feature.h"

int main() {
  using namespace mrvs;
  const Eigen::Vector2d p_WC(0.28, 0.40);
  const double theta = 0.2;
  for (double sigma : {4.0, 8.0, 16.0, 24.0, 32.0}) {
    for (vision::FeatureBackend backend : {vision::FeatureBackend::kOpenCv, vision::FeatureBackend::kVispDot2}) {
      vision::CameraParams cam;
      cam.noise_stddev = sigma;
      render::SceneRenderer renderer(cam, 0.02, 5);
      const vision::CameraModel model(cam);
      vision::FeatureParams fp;
      fp.backend = backend;
      auto extractor = vision::MakeFeatureExtractor(fp, cam);
      std::mt19937 rng(1);
      std::uniform_real_distribution<double> u(40.0, 600.0), v(40.0, 440.0);
      int valid = 0, wrong = 0;
      double sq = 0.0;
      std::map<std::string, int> reasons;
      for (int i = 0; i < 200; ++i) {
        const Eigen::Vector2d uv(u(rng), v(rng));
        const vision::Feature f = extractor->Extract(renderer.Render(p_WC, theta, model.BackProject(p_WC, theta, uv)));
        if (!f.valid) {
          ++reasons[f.reason];
          continue;
        }
        ++valid;
        const double e = std::hypot(f.u_px - uv.x(), f.v_px - uv.y());
        sq += e * e;
        wrong += e > 0.5;
      }
      fmt::print("noise_stddev {:4.0f}  {:<9}  valid {:3} / 200  rms per axis {:.4f} px  wrong {}", sigma,
                 backend == vision::FeatureBackend::kOpenCv ? "opencv" : "visp_dot2", valid,
                 valid ? std::sqrt(sq / (2.0 * valid)) : 0.0, wrong);
      for (const auto& [reason, n] : reasons) fmt::print("  [{}: {}]", reason, n);
      fmt::print("\n");
    }
  }
  return 0;
}
