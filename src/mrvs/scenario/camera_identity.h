#pragma once
// The camera-relevant part of a resolved scenario: every value that changes what mrvs_camera serve
// renders, extracts, answers or writes (camera, feature, target, the frame drops of faults, the seed of
// the image noise, Ty, the arm's reach used to check requested poses, camera.mp4's settings), as sorted
// "key=value" lines, defaults included, and its hash. A controller whose camera runs elsewhere compares
// hashes in the handshake (messaging: lcmt_mrvs_camera_offer) and names the keys that differ.
#include <string>
#include <vector>

#include "mrvs/scenario/scenario.h"

namespace mrvs::scenario {

struct CameraIdentity {
  std::vector<std::string> keys;  // "camera.focal_px=800", sorted
  std::string hash;               // FNV-1a 64 of the lines, 16 hex digits
};

CameraIdentity CameraIdentityOf(const Scenario& s);

/// "camera.focal_px = 800 (camera) vs 1600 (here), ..." for the keys whose values differ or that only
/// one side has; "" when the lists agree.
std::string DescribeKeyDifferences(const std::vector<std::string>& theirs, const std::vector<std::string>& ours);

}  // namespace mrvs::scenario
