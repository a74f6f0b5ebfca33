#include "mrvs/scenario/camera_identity.h"

#include <algorithm>
#include <map>

#include "mrvs/common/format.h"
#include "mrvs/scenario/loader.h"

namespace mrvs::scenario {

namespace {

template <class Array>
std::string List(const Array& a) {
  return FormatList(std::vector<double>(a.begin(), a.end()));
}

const char* TargetTypeName(TargetType t) {
  switch (t) {
    case TargetType::kCircle:
      return "circle";
    case TargetType::kSine:
      return "sine";
    case TargetType::kHarmonics:
      return "harmonics";
  }
  return "?";
}

std::map<std::string, std::string> Split(const std::vector<std::string>& lines) {
  std::map<std::string, std::string> m;
  for (const auto& l : lines) {
    const size_t eq = l.find('=');
    m[l.substr(0, eq)] = eq == std::string::npos ? "" : l.substr(eq + 1);
  }
  return m;
}

}  // namespace

CameraIdentity CameraIdentityOf(const Scenario& s) {
  std::map<std::string, std::string> v;
  const auto D = [](double x) { return FormatDouble(x); };
  v["seed"] = std::to_string(s.seed);
  v["timing.output_period_sec"] = D(s.timing.output_period_sec);
  v["arm.link_lengths_m"] = List(s.arm.link_lengths_m);
  const auto& c = s.camera;
  v["camera.width_px"] = std::to_string(c.width_px);
  v["camera.height_px"] = std::to_string(c.height_px);
  v["camera.focal_px"] = D(c.focal_px);
  v["camera.principal_point_px"] = List(c.principal_point_px);
  v["camera.depth_m"] = D(c.depth_m);
  v["camera.noise_stddev"] = D(c.noise_stddev);
  v["camera.blur_sigma_px"] = D(c.blur_sigma_px);
  v["camera.light_gain"] = D(c.light_gain);
  v["camera.supersampling"] = std::to_string(c.supersampling);
  const auto& f = s.feature;
  v["feature.backend"] = f.backend == vision::FeatureBackend::kOpenCv ? "opencv" : "visp_dot2";
  v["feature.threshold"] = std::to_string(f.threshold);
  v["feature.min_area_px"] = D(f.min_area_px);
  v["feature.border_margin_px"] = D(f.border_margin_px);
  v["feature.min_contrast"] = D(f.min_contrast);
  const auto& t = s.target;
  v["target.type"] = TargetTypeName(t.type);
  v["target.center_m"] = List(t.center_m);
  v["target.period_sec"] = D(t.period_sec);
  v["target.disc_radius_m"] = D(t.disc_radius_m);
  switch (t.type) {  // only the keys of the type in use, so that unused defaults never cause a mismatch
    case TargetType::kCircle:
      v["target.radius_m"] = D(t.radius_m);
      v["target.phase_rad"] = D(t.phase_rad);
      break;
    case TargetType::kSine:
      v["target.order"] = std::to_string(t.order);
      v["target.amplitude_m"] = List(t.amplitude_m);
      v["target.phase_rad"] = List(t.sine_phase_rad);
      break;
    case TargetType::kHarmonics:
      for (size_t i = 0; i < t.terms.size(); ++i) {
        const std::string k = "target.terms[" + std::to_string(i) + "]";
        v[k + ".k"] = std::to_string(t.terms[i].k);
        v[k + ".amplitude_m"] = List(t.terms[i].amplitude_m);
        v[k + ".phase_rad"] = List(t.terms[i].phase_rad);
      }
      break;
  }
  v["faults.drop_frames"] = FormatList(std::vector<double>(s.faults.drop_frames.begin(), s.faults.drop_frames.end()));
  v["faults.drop_every"] = std::to_string(s.faults.drop_every);
  v["output.video"] = s.output.video ? "true" : "false";
  v["output.camera_video_width_px"] = std::to_string(s.output.camera_video_width_px);

  CameraIdentity id;
  std::string text;
  for (const auto& [key, value] : v) {
    id.keys.push_back(key + "=" + value);
    text += id.keys.back() + "\n";
  }
  id.hash = HashText(text);
  return id;
}

std::string DescribeKeyDifferences(const std::vector<std::string>& theirs, const std::vector<std::string>& ours) {
  const auto a = Split(theirs), b = Split(ours);
  std::string out;
  auto add = [&](const std::string& key, const std::string& va, const std::string& vb) {
    if (!out.empty()) out += ", ";
    out += key + " = " + va + " (camera) vs " + vb + " (here)";
  };
  for (const auto& [key, va] : a) {
    const auto it = b.find(key);
    if (it == b.end())
      add(key, va, "-");
    else if (it->second != va)
      add(key, va, it->second);
  }
  for (const auto& [key, vb] : b)
    if (!a.count(key)) add(key, "-", vb);
  return out;
}

}  // namespace mrvs::scenario
