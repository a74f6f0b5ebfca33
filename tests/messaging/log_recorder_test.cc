#include "mrvs/messaging/log_recorder.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/messaging/bus.h"
#include "mrvs/test/private_network.h"
#include "mrvs/test/test_util.h"

namespace mrvs::messaging {
namespace {

using ::testing::HasSubstr;

constexpr const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

struct Event {
  int64_t timestamp;
  std::string channel;
  std::vector<uint8_t> data;
};

// The log as lcm-logplayer reads it, through liblcm's own reader.
std::vector<Event> ReadLog(const std::string& path) {
  std::vector<Event> events;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  EXPECT_NE(log, nullptr) << path;
  if (!log) return events;
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    events.push_back(
        {e->timestamp, std::string(e->channel, static_cast<size_t>(e->channellen)),
         std::vector<uint8_t>(static_cast<uint8_t*>(e->data), static_cast<uint8_t*>(e->data) + e->datalen)});
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(log);
  return events;
}

int64_t WallUtime() {
  timeval tv{};
  ::gettimeofday(&tv, nullptr);
  return int64_t{tv.tv_sec} * 1000000 + tv.tv_usec;
}

std::vector<uint8_t> Payload(size_t n, int seed) {
  std::vector<uint8_t> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = static_cast<uint8_t>((i * 31 + static_cast<size_t>(seed) * 7) & 0xff);
  return p;
}

class LogRecorderTest : public test::ScratchDirTest {
 protected:
  LogRecorderTest() : ScratchDirTest("log_recorder") {}
  void SetUp() override {
    ScratchDirTest::SetUp();
    ASSERT_EQ(test::EnterPrivateNetwork(), "") << "a private network namespace is needed for udpm://";
  }
  std::string LogPath() const { return (dir() / "run.lcmlog").string(); }
};

// What liblcm publishes on the run's channels is in the log, in order, byte for byte, stamped with the
// time it arrived; other channels are not, but count for the senders' numbering (none missing); a
// message too large for one datagram (sent in fragments) is recorded whole.
TEST_F(LogRecorderTest, RecordsEveryMessageOfItsChannelsAsLcmLoggerWould) {
  LogRecorder recorder(kUrl, "MRVS_abc_", LogPath());
  Bus a(kUrl), b(kUrl);  // two senders, numbered each on its own
  std::vector<Event> sent;
  const int64_t t_before = WallUtime();
  for (int i = 0; i < 300; ++i) {
    Bus& bus = i % 3 == 0 ? b : a;
    const std::string channel = i % 5 == 0 ? "MRVS_other_INPUT" : (i % 2 ? "MRVS_abc_ARM_STATE" : "MRVS_abc_FEATURE");
    const std::vector<uint8_t> data = Payload(i == 150 ? 150000 : 40 + static_cast<size_t>(i % 17), i);
    bus.PublishRaw(channel, data.data(), static_cast<int>(data.size()));
    if (channel.rfind("MRVS_abc_", 0) == 0) sent.push_back({0, channel, data});
  }
  const LogCounts c = recorder.Finish();
  const int64_t t_after = WallUtime();
  EXPECT_TRUE(c.complete()) << c.error;
  EXPECT_EQ(c.missing, 0);
  EXPECT_EQ(c.kernel_drops, 0);
  EXPECT_EQ(c.messages, static_cast<int64_t>(sent.size()));
  EXPECT_GE(c.receive_buffer_bytes, 1 << 20);  // at least rmem_max's usual default, 208 KiB, here as root
  int64_t arm = 0;
  for (const Event& e : sent) arm += e.channel == "MRVS_abc_ARM_STATE";
  EXPECT_EQ(c.by_channel.at("MRVS_abc_ARM_STATE"), arm);
  EXPECT_EQ(c.by_channel.count("MRVS_other_INPUT"), 0u);

  const std::vector<Event> logged = ReadLog(LogPath());
  ASSERT_EQ(logged.size(), sent.size());
  int64_t last = 0;
  for (size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(logged[i].channel, sent[i].channel) << i;
    EXPECT_EQ(logged[i].data, sent[i].data) << i;
    EXPECT_GE(logged[i].timestamp, t_before);
    EXPECT_LE(logged[i].timestamp, t_after);
    EXPECT_GE(logged[i].timestamp, last) << "arrival times out of order at " << i;
    last = logged[i].timestamp;
  }
}

// A sender's messages that never came are counted from the gaps in its numbering, per sender, across
// the wrap of the 32-bit counter; a message that arrives after a later one closes its gap again.
TEST_F(LogRecorderTest, CountsTheGapsInEachSendersNumbering) {
  LogRecorder recorder(kUrl, "MRVS_abc_", LogPath());
  auto datagram = [](uint32_t seqno, const std::string& channel) {
    std::vector<uint8_t> d = {0x4c,
                              0x43,
                              0x30,
                              0x32,
                              static_cast<uint8_t>(seqno >> 24),
                              static_cast<uint8_t>(seqno >> 16),
                              static_cast<uint8_t>(seqno >> 8),
                              static_cast<uint8_t>(seqno)};
    d.insert(d.end(), channel.begin(), channel.end());
    d.push_back(0);
    d.insert(d.end(), {1, 2, 3});
    return d;
  };
  sockaddr_in group{};
  group.sin_family = AF_INET;
  group.sin_port = htons(7667);
  ASSERT_EQ(inet_pton(AF_INET, "239.255.76.67", &group.sin_addr), 1);
  auto send_all = [&](int fd, const std::vector<uint32_t>& seqnos, const std::string& channel) {
    for (const uint32_t n : seqnos) {
      const std::vector<uint8_t> d = datagram(n, channel);
      ASSERT_EQ(::sendto(fd, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&group), sizeof group),
                static_cast<ssize_t>(d.size()));
    }
  };
  const int one = ::socket(AF_INET, SOCK_DGRAM, 0), two = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(one, 0);
  ASSERT_GE(two, 0);
  // One: 2 missing (3, 4), then 1 (6) whose gap a late arrival closes, 1 more (8) on another channel.
  send_all(one, {0, 1, 2, 5, 7, 6}, "MRVS_abc_INPUT");
  send_all(one, {9}, "MRVS_other_INPUT");
  // Two: from its first seen number, across the wrap: 0xFFFFFFFE, 0xFFFFFFFF, (0 missing), 1.
  send_all(two, {0xFFFFFFFEu, 0xFFFFFFFFu, 1}, "MRVS_abc_FEATURE");
  ::close(one);
  ::close(two);
  const LogCounts c = recorder.Finish();
  EXPECT_EQ(c.missing, 2 + 1 + 1);
  EXPECT_FALSE(c.complete());
  EXPECT_EQ(c.messages, 6 + 3);
  EXPECT_EQ(ReadLog(LogPath()).size(), 9u);
}

TEST_F(LogRecorderTest, RefusesWhatItCannotRecord) {
  EXPECT_THAT(test::ErrorOf<UserError>([&] { LogRecorder("memq://", "MRVS_abc_", LogPath()); }),
              HasSubstr("only udpm:// URLs"));
  const std::string missing = (dir() / "no" / "such" / "run.lcmlog").string();
  EXPECT_THAT(test::ErrorOf<RunError>([&] { LogRecorder(kUrl, "MRVS_abc_", missing); }),
              HasSubstr("cannot write the LCM log " + missing));
}

// An empty recording is a valid, empty log (lcm-logplayer plays nothing), and complete.
TEST_F(LogRecorderTest, NothingPublishedIsAnEmptyCompleteLog) {
  LogRecorder recorder(kUrl, "MRVS_abc_", LogPath());
  const LogCounts c = recorder.Finish(0.0, 0.0);
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(c.messages, 0);
  EXPECT_TRUE(ReadLog(LogPath()).empty());
}

}  // namespace
}  // namespace mrvs::messaging
