#include "mrvs/messaging/bus.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>

#include "mrvs/common/error.h"
#include "mrvs/messaging/channels.h"
#include "mrvs/messaging/messages.h"
#include "mrvs/test/private_network.h"
#include "mrvs/test/test_util.h"

namespace mrvs::messaging {
namespace {

using ::testing::HasSubstr;

const RunChannels kRun = ChannelsFor("abc123");

template <class Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

// Every type starts with its 8-byte fingerprint, then run_id: the first string length is at byte 8.
std::vector<uint8_t> WithInt32At(std::vector<uint8_t> buf, size_t at, int32_t v) {
  const uint32_t u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) buf[at + static_cast<size_t>(i)] = static_cast<uint8_t>(u >> (24 - 8 * i));
  return buf;
}

// The tests below run on three transports: memq:// (one LCM instance), and udpm:// on this process's
// own network namespace, received by the Bus's own socket and by liblcm's receive thread.
struct Transport {
  const char* name;
  const char* url;
  Bus::Receive receive;
};
void PrintTo(const Transport& t, std::ostream* os) { *os << t.name; }

using test::EnterPrivateNetwork;

class BusOn : public ::testing::TestWithParam<Transport> {
 protected:
  void SetUp() override {
    if (std::string(GetParam().url).rfind("udpm://", 0) == 0) {
      const std::string error = EnterPrivateNetwork();
      ASSERT_EQ(error, "") << "a private network namespace is needed for udpm://";
    }
  }
  Bus Make() const { return Bus(GetParam().url, 64, GetParam().receive); }
};

constexpr const char* kUdpm = "udpm://239.255.76.67:7667?ttl=0";

INSTANTIATE_TEST_SUITE_P(Transports, BusOn,
                         ::testing::Values(Transport{"memq", "memq://", Bus::Receive::kLiblcm},
                                           Transport{"udpm_own_socket", kUdpm, Bus::Receive::kOwnSocket},
                                           Transport{"udpm_liblcm", kUdpm, Bus::Receive::kLiblcm}),
                         [](const ::testing::TestParamInfo<Transport>& p) { return std::string(p.param.name); });

// A message published on a Bus comes back to it (memq://: one instance; udpm://: multicast's loopback).
TEST_P(BusOn, TypedRoundTrip) {
  Bus bus = Make();
  std::vector<lcmt_mrvs_capture_request> got;
  bus.Subscribe<lcmt_mrvs_capture_request>(kRun.capture, [&](const lcmt_mrvs_capture_request& m) { got.push_back(m); });
  lcmt_mrvs_capture_request r{};
  r.run_id = "abc123";
  r.seq = 7;
  r.t_sec = 0.28;
  r.p_WC_m[0] = 0.3;
  r.theta_rad = 1.9;
  bus.Publish(kRun.capture, r);
  EXPECT_TRUE(bus.HandleFor(100));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].run_id, "abc123");
  EXPECT_EQ(got[0].seq, 7);
  EXPECT_EQ(got[0].t_sec, 0.28);
  EXPECT_EQ(got[0].p_WC_m[0], 0.3);
  EXPECT_FALSE(bus.HandleFor(10));  // nothing else queued
  EXPECT_EQ(bus.bad_messages(), 0);
}

TEST_P(BusOn, UndecodableMessagesAreCountedPerChannelAndIgnored) {
  Bus bus = Make();
  int good = 0, control = 0;
  bus.Subscribe<lcmt_mrvs_feature>(kRun.feature, [&](const lcmt_mrvs_feature&) { ++good; });
  bus.Subscribe<lcmt_mrvs_run_control>(kRun.control, [&](const lcmt_mrvs_run_control&) { ++control; });
  const uint8_t junk[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  bus.PublishRaw(kRun.feature, junk, sizeof(junk));  // random bytes
  bus.Publish(kRun.feature, lcmt_mrvs_arm_state{});  // wrong type (fingerprint differs)
  lcmt_mrvs_feature f{};
  f.reason = "x";
  const std::vector<uint8_t> buf = Encode(f);
  bus.PublishRaw(kRun.feature, buf.data(), static_cast<int>(buf.size()) - 3);  // truncated
  bus.PublishRaw(kRun.feature, buf.data(), static_cast<int>(buf.size()));      // good
  lcmt_mrvs_run_control c{};
  const std::vector<uint8_t> cbuf = Encode(c);
  bus.PublishRaw(kRun.control, cbuf.data(), static_cast<int>(cbuf.size()));  // good
  bus.PublishRaw(kRun.control, cbuf.data(), 30);                             // 30 bytes of it
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(bus.HandleFor(100));
  EXPECT_EQ(good, 1);
  EXPECT_EQ(control, 1);
  EXPECT_EQ(bus.bad_messages(), 4);
  EXPECT_EQ(bus.bad_messages_by_channel().at(kRun.feature), 3);
  EXPECT_EQ(bus.bad_messages_by_channel().at(kRun.control), 1);
  EXPECT_EQ(bus.last_bad_message(), kRun.control + " (30 bytes)");
}

// The lengths inside a message are hostile input: lcm-gen's decode trusts them (a string length of 0
// throws std::length_error inside LCM's dispatch, INT32_MIN overflows and reads out of bounds), so the
// wire check refuses them before decode, and the message is only counted.
TEST_P(BusOn, HostileLengthsAreRefusedBeforeDecode) {
  Bus bus = Make();
  int good = 0;
  bus.Subscribe<lcmt_mrvs_run_control>(kRun.control, [&](const lcmt_mrvs_run_control&) { ++good; });
  bus.Subscribe<lcmt_mrvs_camera_offer>(kCameraOfferChannel, [&](const lcmt_mrvs_camera_offer&) { ++good; });
  lcmt_mrvs_run_control c{};
  c.run_id = "abc123";
  c.text = "hello";
  const std::vector<uint8_t> buf = Encode(c);
  for (int32_t len : {0, -1, std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max(), 3}) {
    const auto bad = WithInt32At(buf, 8, len);  // 3: shorter than "abc123" + NUL, so the walk misaligns
    bus.PublishRaw(kRun.control, bad.data(), static_cast<int>(bad.size()));
  }
  auto nul = buf;
  nul[12 + 2] = 0;  // a NUL inside run_id: its encoding would not round-trip
  bus.PublishRaw(kRun.control, nul.data(), static_cast<int>(nul.size()));
  auto trailing = buf;
  trailing.push_back(0);  // a byte after the end
  bus.PublishRaw(kRun.control, trailing.data(), static_cast<int>(trailing.size()));

  lcmt_mrvs_camera_offer o{};
  o.keys = {"a=1", "b=2"};
  o.num_keys = 2;
  const std::vector<uint8_t> obuf = Encode(o);
  // num_keys sits after the fingerprint, run_id (4 + 1), seq (8), kind (1), three empty strings (3 x 5).
  const size_t at_num_keys = 8 + 5 + 8 + 1 + 15;
  for (int32_t n : {-1, std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max(), 3}) {
    const auto bad = WithInt32At(obuf, at_num_keys, n);
    bus.PublishRaw(kCameraOfferChannel, bad.data(), static_cast<int>(bad.size()));
  }
  bus.PublishRaw(kCameraOfferChannel, obuf.data(), static_cast<int>(obuf.size()));  // good
  bus.PublishRaw(kRun.control, buf.data(), static_cast<int>(buf.size()));           // good
  while (bus.HandleFor(50)) {
  }
  EXPECT_EQ(good, 2);
  EXPECT_EQ(bus.bad_messages(), 11);
}

TEST(Bus, PublishRefusesAMessageThatDoesNotEncodeWhole) {
  Bus bus("memq://");
  lcmt_mrvs_run_control c{};
  c.text = std::string("a\0b", 3);  // LCM encodes strings up to the first NUL: 2 bytes short
  try {
    bus.Publish(kRun.control, c);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_STREQ(e.what(), ("cannot encode a lcmt_mrvs_run_control message for " + kRun.control +
                            " (a text field holds a NUL byte?)")
                               .c_str());
  }
}

// What a subscriber throws never unwinds through LCM's C code: HandleFor rethrows it, and the bus goes on.
TEST_P(BusOn, ASubscriberExceptionIsRethrownByHandleFor) {
  Bus bus = Make();
  int calls = 0;
  bus.Subscribe<lcmt_mrvs_run_control>(kRun.control, [&](const lcmt_mrvs_run_control& m) {
    ++calls;
    if (m.text == "throw") throw RunError("subscriber failed");
  });
  lcmt_mrvs_run_control c{};
  c.text = "throw";
  bus.Publish(kRun.control, c);
  EXPECT_THROW(bus.HandleFor(100), RunError);
  c.text = "ok";
  bus.Publish(kRun.control, c);
  EXPECT_TRUE(bus.HandleFor(100));
  EXPECT_EQ(calls, 2);
}

TEST_P(BusOn, OtherRunsTrafficIsCountedAsForeignAndNeverDelivered) {
  Bus bus = Make();
  int mine = 0;
  bus.Subscribe<lcmt_mrvs_feature>(kRun.feature, [&](const lcmt_mrvs_feature&) { ++mine; });
  bus.CountForeignExcept(kRun.prefix);
  const RunChannels other = ChannelsFor("zz9");
  bus.Publish(other.feature, lcmt_mrvs_feature{});
  bus.Publish(other.control, lcmt_mrvs_run_control{});
  bus.Publish("MRVS_FEATURE", lcmt_mrvs_feature{});          // an older release's shared channel
  bus.Publish(kCameraCallChannel, lcmt_mrvs_camera_call{});  // discovery: not foreign
  bus.Publish("OTHER_PROJECT", lcmt_mrvs_feature{});         // not this project's: not seen at all
  bus.Publish(kRun.feature, lcmt_mrvs_feature{});
  while (bus.HandleFor(50)) {
  }
  EXPECT_EQ(mine, 1);
  EXPECT_EQ(bus.foreign_messages(), 3);
  bus.NoteForeign();
  EXPECT_EQ(bus.foreign_messages(), 4);
  bus.CountForeignExcept("");  // stops counting
  bus.Publish(other.feature, lcmt_mrvs_feature{});
  while (bus.HandleFor(50)) {
  }
  EXPECT_EQ(bus.foreign_messages(), 4);
}

TEST_P(BusOn, UnsubscribeStopsDelivery) {
  Bus bus = Make();
  int n = 0;
  const int token = bus.Subscribe<lcmt_mrvs_feature>(kRun.feature, [&](const lcmt_mrvs_feature&) { ++n; });
  bus.Publish(kRun.feature, lcmt_mrvs_feature{});
  EXPECT_TRUE(bus.HandleFor(100));
  bus.Unsubscribe(token);
  bus.Publish(kRun.feature, lcmt_mrvs_feature{});
  EXPECT_FALSE(bus.HandleFor(50));
  EXPECT_EQ(n, 1);
}

int ThreadsOfThisProcess() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/task")) ++n;
  return n;
}

// The Bus's own socket receives what liblcm sends, as liblcm's receiving does: the same messages in the
// same order, short ones and one in fragments (LCM fragments a message of more than 65 499 bytes), and
// without a thread of its own (liblcm's receiving starts one: the wake-ups it costs are why).
TEST(BusOwnSocket, ReceivesWhatLiblcmSendsAsLiblcmDoesWithoutAThread) {
  ASSERT_EQ(EnterPrivateNetwork(), "");
  const int threads0 = ThreadsOfThisProcess();
  Bus own(kUdpm, 64, Bus::Receive::kOwnSocket);
  ASSERT_TRUE(own.receives_itself());
  std::vector<std::string> got_own, got_liblcm;
  own.Subscribe<lcmt_mrvs_run_control>(kRun.control,
                                       [&](const lcmt_mrvs_run_control& m) { got_own.push_back(m.text); });
  EXPECT_FALSE(own.HandleFor(0));
  EXPECT_EQ(ThreadsOfThisProcess(), threads0);

  Bus other(kUdpm, 64, Bus::Receive::kLiblcm);
  ASSERT_FALSE(other.receives_itself());
  other.Subscribe<lcmt_mrvs_run_control>(kRun.control,
                                         [&](const lcmt_mrvs_run_control& m) { got_liblcm.push_back(m.text); });
  EXPECT_EQ(ThreadsOfThisProcess(), threads0 + 1);  // liblcm's receive thread

  lcm_t* sender = lcm_create(kUdpm);  // liblcm alone, as another LCM program on the URL
  ASSERT_NE(sender, nullptr);
  std::vector<std::string> sent;
  // 65 400 bytes of text still fit one datagram; 65 600 and 120 000 do not: two fragments each.
  for (size_t n : {size_t{0}, size_t{5}, size_t{1000}, size_t{65400}, size_t{65600}, size_t{120000}, size_t{7}}) {
    lcmt_mrvs_run_control c{};
    c.run_id = "abc123";
    c.text = std::string(n, 'a');
    for (size_t i = 0; i < n; i += 97) c.text[i] = static_cast<char>('a' + (i / 97) % 26);
    sent.push_back(c.text);
    const std::vector<uint8_t> buf = Encode(c);
    ASSERT_EQ(lcm_publish(sender, kRun.control.c_str(), buf.data(), static_cast<unsigned>(buf.size())), 0);
    lcm_publish(sender, "MRVS_SOMEONE_ELSE", buf.data(), static_cast<unsigned>(buf.size()));  // not subscribed
    while (got_own.size() < sent.size() && own.HandleFor(1000)) {
    }
    while (got_liblcm.size() < sent.size() && other.HandleFor(1000)) {
    }
  }
  lcm_destroy(sender);
  EXPECT_EQ(got_own.size(), sent.size());
  EXPECT_TRUE(got_own == sent) << "the own socket's messages differ from what was sent";
  EXPECT_TRUE(got_liblcm == sent) << "liblcm's messages differ from what was sent";
  EXPECT_FALSE(own.HandleFor(20));  // nothing else: the unsubscribed channel is dropped
  EXPECT_EQ(own.bad_messages(), 0);
  EXPECT_EQ(own.malformed_datagrams(), 0);
}

// The kernel keeps what the Bus does not subscribe to out of its socket (a socket filter): what is not
// LCM's, other channels, one whose name only starts like a subscribed one, a datagram cut inside the
// channel's name. None of it wakes HandleFor; a fragment after a message's first passes (it names no
// channel) and is dropped by the assembler. The subscribed channel's message after it arrives.
TEST(BusOwnSocket, OnlyTheSubscribedChannelsReachTheSocket) {
  ASSERT_EQ(EnterPrivateNetwork(), "");
  Bus bus(kUdpm, 64, Bus::Receive::kOwnSocket);
  int n = 0;
  bus.Subscribe<lcmt_mrvs_run_control>(kRun.control, [&](const lcmt_mrvs_run_control&) { ++n; });
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(7667);
  ASSERT_EQ(inet_pton(AF_INET, "239.255.76.67", &to.sin_addr), 1);
  auto send = [&](const std::vector<uint8_t>& d) {
    ASSERT_EQ(::sendto(fd, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(d.size()));
  };
  auto lcm_short = [](const std::string& channel, bool nul) {
    std::string d("LC02\0\0\0\1", 8);
    d += channel;
    if (nul) d.push_back('\0');
    return std::vector<uint8_t>(d.begin(), d.end());
  };
  send({1, 2, 3});                                    // shorter than a header
  send({'X', 'Y', 'Z', '0', 0, 0, 0, 1, 'M', 0, 1});  // another magic
  std::vector<uint8_t> long_channel = lcm_short(std::string(100, 'M'), true);
  send(long_channel);
  send(lcm_short(kRun.control + "X", true));                                   // starts like the subscribed channel
  send(lcm_short(kRun.control, false));                                        // cut before the channel's NUL
  send(lcm_short(kRun.control.substr(0, 10), true));                           // a part of it
  send(lcm_short(ChannelsFor("zz9").control, true));                           // another run's
  send({'L', 'C', '0', '3', 0, 0, 0, 3, 0, 0, 0, 9, 0, 0, 0, 0, 0, 5, 0, 2});  // fragment 5 of 2
  ::close(fd);
  EXPECT_FALSE(bus.HandleFor(50));
  EXPECT_EQ(bus.malformed_datagrams(), 1);  // the fragment, the only one that passed the filter
  lcmt_mrvs_run_control c{};
  bus.Publish(kRun.control, c);
  EXPECT_TRUE(bus.HandleFor(1000));
  EXPECT_EQ(n, 1);
  EXPECT_EQ(bus.bad_messages(), 0);
}

// A Bus that does not read for a while (a camera that renders, a worker between runs) while other runs
// flood the URL: its socket's queue holds only its own channels, so nothing of its own is lost, and
// other runs' messages are still counted as foreign, from a socket of their own. (Without the filter the
// kernel's queue of 208 KiB would be full long before the flood's end, and the message dropped.)
TEST(BusOwnSocket, AnIdleBusMissesNothingOfItsOwnWhileOtherRunsFloodTheUrl) {
  ASSERT_EQ(EnterPrivateNetwork(), "");
  Bus bus(kUdpm, 64, Bus::Receive::kOwnSocket);
  std::vector<int64_t> got;
  bus.Subscribe<lcmt_mrvs_capture_request>(kRun.capture,
                                           [&](const lcmt_mrvs_capture_request& m) { got.push_back(m.seq); });
  bus.CountForeignExcept(kRun.prefix);
  lcm_t* other = lcm_create(kUdpm);
  ASSERT_NE(other, nullptr);
  const RunChannels zz = ChannelsFor("zz9");
  const std::vector<uint8_t> state = Encode(lcmt_mrvs_arm_state{});
  for (int i = 0; i < 5000; ++i) {
    lcm_publish(other, zz.arm_state.c_str(), state.data(), static_cast<unsigned>(state.size()));
    lcm_publish(other, "OTHER_PROJECT", state.data(), static_cast<unsigned>(state.size()));
    lcm_publish(other, kCameraCallChannel, state.data(), static_cast<unsigned>(state.size()));
  }
  lcmt_mrvs_capture_request r{};
  r.run_id = "abc123";
  r.seq = 42;
  const std::vector<uint8_t> mine = Encode(r);
  lcm_publish(other, kRun.capture.c_str(), mine.data(), static_cast<unsigned>(mine.size()));
  lcm_destroy(other);
  EXPECT_TRUE(bus.HandleFor(1000));
  EXPECT_EQ(got, std::vector<int64_t>{42});
  const int64_t foreign = bus.foreign_messages();
  EXPECT_GT(foreign, 0);  // what the foreign socket's own queue held of the 5000
  EXPECT_LE(foreign, 5000);
  EXPECT_FALSE(bus.HandleFor(20));
}

TEST(BusOwnSocket, TheEnvironmentChoosesTheReceiverAndABadValueIsAUserError) {
  ASSERT_EQ(EnterPrivateNetwork(), "");
  test::ScopedEnv receive("MRVS_LCM_RECEIVE", nullptr);
  EXPECT_TRUE(Bus(kUdpm).receives_itself());
  EXPECT_FALSE(Bus("memq://").receives_itself());  // liblcm delivers within the instance
  receive.Set("liblcm");
  EXPECT_FALSE(Bus(kUdpm).receives_itself());
  receive.Set("socket");
  EXPECT_TRUE(Bus(kUdpm).receives_itself());
  receive.Set("thread");
  try {
    Bus bus(kUdpm);
    FAIL() << "no error";
  } catch (const UserError& e) {
    EXPECT_STREQ(e.what(), "MRVS_LCM_RECEIVE=thread: use socket (the default) or liblcm");
  }
}

TEST(Bus, BadUrlIsARunError) { EXPECT_THROW(Bus("nonsense://x"), RunError); }

TEST(Bus, CheckUrlAcceptsOnlyMulticastOrTheDefault) {
  EXPECT_NO_THROW(CheckUrl(""));
  EXPECT_NO_THROW(CheckUrl("udpm://239.255.76.67:7667?ttl=1"));
  try {
    CheckUrl("memq://");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--lcm-url memq://: memq:// carries messages only inside one process"));
  }
  try {
    CheckUrl("garbage://x");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_STREQ(e.what(),
                 "--lcm-url garbage://x: unsupported; use udpm://GROUP:PORT?ttl=N (UDP multicast) or "
                 "leave it out for LCM's default");
  }
}

TEST(Channels, EachRunHasItsOwnChannels) {
  const RunChannels c = ChannelsFor("3fa9c01b22de");
  EXPECT_EQ(c.prefix, "MRVS_3fa9c01b22de_");
  EXPECT_EQ(c.capture, "MRVS_3fa9c01b22de_CAPTURE");
  EXPECT_EQ(c.feature, "MRVS_3fa9c01b22de_FEATURE");
  EXPECT_EQ(c.arm_state, "MRVS_3fa9c01b22de_ARM_STATE");
  EXPECT_EQ(c.control, "MRVS_3fa9c01b22de_CONTROL");
  EXPECT_TRUE(IsDiscoveryChannel(kCameraCallChannel));
  EXPECT_FALSE(IsDiscoveryChannel(c.control));
}

TEST(Channels, RunIdsAreChannelSafe) {
  for (const char* bad : {"", "ABC", "a.b", "a_b", "a*", "0123456789012345678901234567890123"}) {
    EXPECT_FALSE(IsValidRunId(bad)) << bad;
    EXPECT_THROW(CheckRunId(bad), UserError) << bad;
  }
  try {
    CheckRunId("x.y");
    FAIL();
  } catch (const UserError& e) {
    EXPECT_STREQ(e.what(), "--run-id 'x.y': must be 1 to 32 characters of a-z and 0-9");
  }
  std::set<std::string> ids;
  for (int i = 0; i < 100; ++i) {
    const std::string id = NewRunId();
    EXPECT_EQ(id.size(), 12u);
    EXPECT_TRUE(IsValidRunId(id)) << id;
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 100u);  // 48 random bits: a repeat among 100 has probability ~2e-11
}

}  // namespace
}  // namespace mrvs::messaging
