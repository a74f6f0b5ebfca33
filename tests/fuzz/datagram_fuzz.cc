// Fuzz target: whatever arrives on a udpm:// URL's port, as the Bus's own socket hands it to
// messaging::DatagramAssembler. The input is a sequence of datagrams: [sender][length: 2 bytes][bytes].
// Nothing may crash, and what comes out must be a message LCM could have sent: a NUL-terminated channel
// of at most 63 bytes that is wanted, a payload of at most the limits, the unfinished ones bounded.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "mrvs/messaging/udpm_receiver.h"

namespace {

using mrvs::messaging::DatagramAssembler;

void Require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Channels starting with 'A' or 'M' are wanted.
  DatagramAssembler a([](const char* ch) { return ch[0] == 'A' || ch[0] == 'M'; });
  size_t at = 0;
  std::vector<uint8_t> datagram;
  while (at + 3 <= size) {
    const uint64_t sender = data[at] % 4;
    const size_t n = std::min<size_t>(size - at - 3, (size_t{data[at + 1]} << 8) | data[at + 2]);
    datagram.assign(data + at + 3, data + at + 3 + n);  // a copy of its own, as the socket's buffer is
    at += 3 + n;
    DatagramAssembler::Message m;
    if (a.Add(sender, datagram.data(), datagram.size(), &m)) {
      const size_t len = strnlen(m.channel, DatagramAssembler::kMaxChannel + 1);
      Require(len <= DatagramAssembler::kMaxChannel);
      Require(m.channel[0] == 'A' || m.channel[0] == 'M');
      Require(m.size <= DatagramAssembler::kMaxFragmentedMessage);
      if (m.size > 0) Require(m.data != nullptr);
      volatile uint8_t sink = 0;
      for (size_t i = 0; i < m.size; ++i) sink = sink ^ m.data[i];  // every byte readable
    }
    Require(a.unfinished() <= DatagramAssembler::kMaxUnfinished);
  }
  return 0;
}
