// LCM's round trip through messaging::Bus between two processes: a capture request sent, answered by a
// second process with a feature message, received; ROUNDS times, with liblcm's receiving and with the
// Bus's own socket, interleaved in blocks, optionally beside BUSY busy-looping processes. Prints the
// median and the 90th percentile of each. udpm:// needs a multicast route: run it in a private network
// namespace,
//   tests/e2e/netns.sh build/release/bench/bus_roundtrip [ROUNDS=2000] [BUSY=0]
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <fmt/core.h>

#include "mrvs/messaging/bus.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/messaging/messages.h"

namespace {

using mrvs::messaging::Bus;
constexpr const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

// The answering process: each request on the capture channel gets a feature of the same seq.
[[noreturn]] void Answer(Bus::Receive receive, const mrvs::messaging::RunChannels& ch) {
  Bus bus(kUrl, 64, receive);
  bus.Subscribe<mrvs::lcmt_mrvs_capture_request>(ch.capture, [&](const mrvs::lcmt_mrvs_capture_request& r) {
    mrvs::lcmt_mrvs_feature f{};
    f.run_id = r.run_id;
    f.seq = r.seq;
    bus.Publish(ch.feature, f);
  });
  for (;;) bus.HandleFor(1000);
}

std::vector<double> Rounds(Bus::Receive receive, int rounds) {
  const mrvs::messaging::RunChannels ch = mrvs::messaging::ChannelsFor("bench1");
  const pid_t child = ::fork();
  if (child == 0) Answer(receive, ch);
  Bus bus(kUrl, 64, receive);
  int64_t answered = -1;
  bus.Subscribe<mrvs::lcmt_mrvs_feature>(ch.feature, [&](const mrvs::lcmt_mrvs_feature& f) { answered = f.seq; });
  mrvs::lcmt_mrvs_capture_request r{};
  r.run_id = "bench1";
  std::vector<double> us;
  for (int i = -50; i < rounds; ++i) {  // the first 50: until the child listens, and warm
    r.seq = i + 1000;
    const auto t0 = std::chrono::steady_clock::now();
    bus.Publish(ch.capture, r);
    const auto give_up = t0 + std::chrono::milliseconds(i < 0 ? 100 : 2000);
    while (answered != r.seq && std::chrono::steady_clock::now() < give_up) bus.HandleFor(10);
    if (answered == r.seq && i >= 0)
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    std::this_thread::sleep_for(std::chrono::microseconds(500));  // as between frames: both sides asleep
  }
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  return us;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 2000;
  const int busy = argc > 2 ? std::atoi(argv[2]) : 0;
  if (rounds < 10 || busy < 0) {
    std::fprintf(stderr, "usage: bus_roundtrip [ROUNDS >= 10] [BUSY >= 0]\n");
    return 2;
  }
  std::vector<pid_t> hogs;
  for (int i = 0; i < busy; ++i) {
    const pid_t p = ::fork();
    if (p == 0)
      for (volatile unsigned long n = 0;; n = n + 1) {
      }
    hogs.push_back(p);
  }
  std::vector<double> liblcm, own;
  for (int block = 0; block < 4; ++block) {  // interleaved: liblcm, own socket, liblcm, ...
    for (double x : Rounds(Bus::Receive::kLiblcm, rounds / 4)) liblcm.push_back(x);
    for (double x : Rounds(Bus::Receive::kOwnSocket, rounds / 4)) own.push_back(x);
  }
  for (pid_t p : hogs) {
    ::kill(p, SIGKILL);
    ::waitpid(p, nullptr, 0);
  }
  fmt::print("LCM round trip between two processes ({} rounds each, {} busy processes beside), us:\n", rounds, busy);
  fmt::print("  liblcm's receive thread: median {:.0f}, p90 {:.0f} ({} answered)\n", Quantile(liblcm, 0.5),
             Quantile(liblcm, 0.9), liblcm.size());
  fmt::print("  the Bus's own socket:    median {:.0f}, p90 {:.0f} ({} answered)\n", Quantile(own, 0.5),
             Quantile(own, 0.9), own.size());
  fmt::print("  ratio of the medians: {:.2f}\n", Quantile(own, 0.5) / Quantile(liblcm, 0.5));
  return 0;
}
