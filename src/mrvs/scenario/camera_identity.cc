#include "mrvs/scenario/camera_identity.h"

#include <algorithm>
#include <iterator>
#include <map>
#include <string>

#include "mrvs/scenario/loader.h"

namespace mrvs::scenario {

namespace {

// What changes what the camera does, of the resolved scenario's keys (keys.h): whole sections, and the
// keys of others that the camera uses (Ty, the seed of the image noise, the arm's reach that bounds the
// requested poses, the frame drops, camera.mp4's settings). A section's keys are those of its type in use
// (keys.h's Visit), so that an unused default never causes a mismatch.
constexpr const char* kCameraSections[] = {"camera", "feature", "target"};
constexpr const char* kCameraKeys[] = {
    "seed",         "timing.output_period_sec",    "arm.link_lengths_m", "faults.drop_frames", "faults.drop_every",
    "output.video", "output.camera_video_width_px"};

bool ConcernsTheCamera(const std::string& key) {
  for (const char* section : kCameraSections) {
    const size_t n = std::char_traits<char>::length(section);
    if (key.compare(0, n, section) == 0 && key.size() > n && key[n] == '.') return true;
  }
  return std::find(std::begin(kCameraKeys), std::end(kCameraKeys), key) != std::end(kCameraKeys);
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
  for (auto& [key, value] : ResolvedKeys(s))
    if (ConcernsTheCamera(key)) v[key] = std::move(value);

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
