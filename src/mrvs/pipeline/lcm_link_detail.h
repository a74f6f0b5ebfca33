#pragma once
// What the two sides of the LCM link (lcm_link.cc: the controller's, camera_link.cc: the camera's) share
// and nobody else needs.
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>

#include "mrvs/messaging/messages.h"

namespace mrvs::pipeline::link_detail {

using Clock = std::chrono::steady_clock;
using Control = mrvs::lcmt_mrvs_run_control;
using Offer = mrvs::lcmt_mrvs_camera_offer;

inline double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kReadyIntervalSec = 0.1;  // READY and camera calls are repeated this often
constexpr int kPollMs = 20;

inline mrvs::lcmt_mrvs_run_control ControlMessage(const std::string& run_id, int64_t seq, int8_t kind,
                                                  const char* sender, double t_sec, const std::string& text) {
  mrvs::lcmt_mrvs_run_control c;
  c.run_id = run_id;
  c.seq = seq;
  c.t_sec = t_sec;
  c.kind = kind;
  c.sender = sender;
  c.text = text;
  return c;
}

inline std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown-host";
  return buf;
}

}  // namespace mrvs::pipeline::link_detail
