#include "mrvs/messaging/channels.h"

#include <sys/random.h>

#include <cerrno>
#include <cstdint>

#include <fmt/format.h>

#include "mrvs/common/error.h"

namespace mrvs::messaging {

bool IsValidRunId(const std::string& run_id) {
  bool ok = !run_id.empty() && run_id.size() <= 32;
  for (char c : run_id) ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'));
  return ok;
}

void CheckRunId(const std::string& run_id) {
  if (!IsValidRunId(run_id)) throw UserError("--run-id '" + run_id + "': must be 1 to 32 characters of a-z and 0-9");
}

RunChannels ChannelsFor(const std::string& run_id) {
  CheckRunId(run_id);
  RunChannels c;
  c.prefix = std::string(kChannelPrefix) + run_id + "_";
  c.capture = c.prefix + "CAPTURE";
  c.feature = c.prefix + "FEATURE";
  c.arm_state = c.prefix + "ARM_STATE";
  c.input = c.prefix + "INPUT";
  c.control = c.prefix + "CONTROL";
  return c;
}

std::string NewRunId() {
  uint8_t bytes[6];
  size_t got = 0;
  while (got < sizeof(bytes)) {
    const ssize_t n = getrandom(bytes + got, sizeof(bytes) - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw RunError("cannot read the system's random source for a run id");
    got += static_cast<size_t>(n);
  }
  return fmt::format("{:02x}", fmt::join(bytes, ""));
}

bool IsDiscoveryChannel(const std::string& channel) {
  return channel == kCameraCallChannel || channel == kCameraOfferChannel;
}

}  // namespace mrvs::messaging
