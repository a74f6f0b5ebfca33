// mrvs_camera snapshot --config F --p_WC X,Y [--theta RAD] --p_WO X,Y --out frame.png
// Renders the frame the scenario's camera sees at p_WC, theta with the target at p_WO (metres in the world
// plane, radians), with the scenario's image effects; writes it as PNG; extracts the feature with the
// scenario's backend and prints one JSON object: the extracted centre and its validity, the camera
// model's centre (u_true_px, v_true_px), the area, the reason when invalid and the times taken.
#include <string>

#include <fmt/core.h>

#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"
#include "mrvs/io/json.h"
#include "mrvs/io/png.h"
#include "mrvs/render/osmesa_library.h"
#include "mrvs/render/scene_renderer.h"
#include "mrvs/scenario/keys.h"
#include "mrvs/vision/camera_model.h"
#include "mrvs/vision/feature.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

Eigen::Vector2d PairFlag(const cli::Args& args, const std::string& flag) {
  if (!args.values.count(flag)) throw UserError("snapshot needs --" + flag + " X,Y (metres in the world plane)");
  const auto [x, y] = cli::ParsePair("--" + flag, args.values.at(flag));
  return {x, y};
}

int Snapshot(const cli::Args& args) {
  render::StartLoadingOsMesa();  // beside the scenario's loading
  const scenario::Scenario s = LoadScenario(args);
  const Eigen::Vector2d p_WC = PairFlag(args, "p_WC");
  const Eigen::Vector2d p_WO = PairFlag(args, "p_WO");
  const double theta = args.values.count("theta") ? cli::ParseNumber("--theta", args.values.at("theta")) : 0.0;
  if (!args.out) throw UserError("snapshot needs --out FILE.png (the rendered frame)");
  const std::string png = *args.out;
  if (png.size() < 5 || png.substr(png.size() - 4) != ".png")
    throw UserError("--out " + png + ": the frame is written as PNG, name a .png file");

  render::SceneRenderer renderer(s.camera, s.target.disc_radius_m, s.seed);
  const cv::Mat& image = renderer.Render(p_WC, theta, p_WO);
  auto extractor = vision::MakeFeatureExtractor(s.feature, s.camera);
  const vision::Feature f = extractor->Extract(image);
  const Eigen::Vector2d uv_true = renderer.camera().Project(p_WC, theta, p_WO);

  io::WritePng(png, image);

  io::Json j = io::Json::object();
  j["u_px"] = f.u_px;
  j["v_px"] = f.v_px;
  j["valid"] = f.valid;
  j["area_px"] = f.area_px;
  j["u_true_px"] = uv_true.x();
  j["v_true_px"] = uv_true.y();
  j["reason"] = f.reason;
  j["backend"] = scenario::NameOf(scenario::FeatureBackendNames(), s.feature.backend);
  j["render_time_us"] = renderer.last_render_time_us();
  j["extract_time_us"] = f.extract_time_us;
  j["png"] = png;
  fmt::print("{}\n", io::DumpJson(j));
  return 0;
}

MRVS_SUBCOMMAND({"snapshot",
                 "render one frame at the given poses, write it as PNG (--out FILE.png) and print the "
                 "extracted and the true feature as JSON",
                 {{"p_WC", "X,Y", "camera position in the world plane [m] (snapshot)"},
                  {"theta", "RAD", "camera rotation theta = q1 + q2 [rad], default 0 (snapshot)"},
                  {"p_WO", "X,Y", "target position in the world plane [m] (snapshot)"}},
                 Snapshot});

}  // namespace
}  // namespace mrvs::apps
