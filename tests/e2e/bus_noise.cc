// Test tool: publishes random bytes, truncated messages and messages of the wrong type on the pipeline's
// channels for a while, so that e2e tests can check that both processes ignore and count them.
//   usage: bus_noise LCM_URL SECONDS MESSAGES_PER_SECOND
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/messages.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: bus_noise LCM_URL SECONDS MESSAGES_PER_SECOND\n");
    return 2;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) {
    std::fprintf(stderr, "bus_noise: cannot start LCM on %s\n", argv[1]);
    return 1;
  }
  const double seconds = std::atof(argv[2]);
  const double rate = std::atof(argv[3]);
  std::mt19937 rng(12345);
  const char* channels[] = {mrvs::messaging::kCaptureChannel, mrvs::messaging::kFeatureChannel,
                            mrvs::messaging::kControlChannel};
  const auto t0 = std::chrono::steady_clock::now();
  long sent = 0;
  mrvs::lcmt_mrvs_arm_state wrong{};  // a valid message of the wrong type for every channel above
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    const char* ch = channels[sent % 3];
    switch ((sent / 3) % 3) {
      case 0: {  // random bytes
        std::vector<uint8_t> junk(1 + rng() % 200);
        for (auto& b : junk) b = static_cast<uint8_t>(rng());
        lcm.publish(ch, junk.data(), static_cast<unsigned>(junk.size()));
        break;
      }
      case 1:  // wrong type
        lcm.publish(ch, &wrong);
        break;
      case 2: {  // a truncated message of the right type
        mrvs::lcmt_mrvs_feature f{};
        f.seq = 1 << 30;
        std::vector<uint8_t> buf(static_cast<size_t>(f.getEncodedSize()));
        f.encode(buf.data(), 0, static_cast<int>(buf.size()));
        lcm.publish(ch, buf.data(), static_cast<unsigned>(buf.size() / 2));
        break;
      }
    }
    ++sent;
    std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / rate));
  }
  std::printf("%ld\n", sent);
  return 0;
}
