#pragma once
// Channel names and run ids. Every run has a run id (NewRunId: 12 random hex digits, or one given with
// --run-id) and channels of its own, MRVS_<run id>_<ROLE>, so that LCM's subscription filter drops other
// runs' traffic on the same URL before it reaches a subscription's receive queue; every message also
// carries the run id, and one naming another run is counted as foreign and ignored. Two channels are
// shared by all runs: the discovery of a camera that runs elsewhere (MRVS_CAMERA_CALL / _OFFER).
//
// The run id keeps runs apart by accident, not against an attacker: LCM has no authentication, and
// whoever is on the bus can read a run id and publish on its channels (docs/ARCHITECTURE.md).
#include <string>

namespace mrvs::messaging {

inline constexpr const char* kChannelPrefix = "MRVS_";
inline constexpr const char* kCameraCallChannel = "MRVS_CAMERA_CALL";    // lcmt_mrvs_camera_call
inline constexpr const char* kCameraOfferChannel = "MRVS_CAMERA_OFFER";  // lcmt_mrvs_camera_offer

/// The channels of one run.
struct RunChannels {
  std::string prefix;     // MRVS_<run id>_
  std::string capture;    // lcmt_mrvs_capture_request, controller -> camera
  std::string feature;    // lcmt_mrvs_feature, camera -> controller
  std::string arm_state;  // lcmt_mrvs_arm_state, controller -> anyone watching
  std::string input;      // lcmt_mrvs_input, controller -> anyone watching
  std::string control;    // lcmt_mrvs_run_control, both ways
};

/// UserError unless `run_id` is 1 to 32 characters of [a-z0-9] (it becomes part of channel names, which
/// LCM matches as regular expressions).
void CheckRunId(const std::string& run_id);
bool IsValidRunId(const std::string& run_id);
RunChannels ChannelsFor(const std::string& run_id);
/// 12 hex digits from the system's random source: unique across the processes and hosts of one bus.
std::string NewRunId();
bool IsDiscoveryChannel(const std::string& channel);

}  // namespace mrvs::messaging
