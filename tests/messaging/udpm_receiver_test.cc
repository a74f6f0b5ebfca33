#include "mrvs/messaging/udpm_receiver.h"

#include <gtest/gtest.h>
#include <linux/filter.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "mrvs/test/test_util.h"

namespace mrvs::messaging {
namespace {

using Datagram = std::vector<uint8_t>;

void PutU32(Datagram* d, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) d->push_back(static_cast<uint8_t>(v >> s));
}
void PutU16(Datagram* d, uint16_t v) {
  d->push_back(static_cast<uint8_t>(v >> 8));
  d->push_back(static_cast<uint8_t>(v));
}

// A message as LCM's sender lays it out (lcm_udpm_publish): one "LC02" datagram when the channel, its NUL
// and the payload fit in `max_short` bytes, else "LC03" fragments of `fragment` bytes, the first of them
// starting with the channel (LCM: 65 499 and 65 487; smaller here, to make many fragments).
std::vector<Datagram> LcmDatagrams(uint32_t seqno, const std::string& channel, const std::string& payload,
                                   size_t max_short = 65499, size_t fragment = 65487) {
  std::vector<Datagram> out;
  if (channel.size() + 1 + payload.size() <= max_short) {
    Datagram d;
    PutU32(&d, 0x4c433032);
    PutU32(&d, seqno);
    d.insert(d.end(), channel.begin(), channel.end());
    d.push_back(0);
    d.insert(d.end(), payload.begin(), payload.end());
    out.push_back(d);
    return out;
  }
  const size_t total = channel.size() + 1 + payload.size();
  const size_t count = total / fragment + (total % fragment ? 1 : 0);
  size_t offset = 0;
  for (size_t k = 0; k < count; ++k) {
    Datagram d;
    PutU32(&d, 0x4c433033);
    PutU32(&d, seqno);
    PutU32(&d, static_cast<uint32_t>(payload.size()));
    PutU32(&d, static_cast<uint32_t>(offset));
    PutU16(&d, static_cast<uint16_t>(k));
    PutU16(&d, static_cast<uint16_t>(count));
    size_t room = fragment;
    if (k == 0) {
      d.insert(d.end(), channel.begin(), channel.end());
      d.push_back(0);
      room -= channel.size() + 1;
    }
    const size_t len = std::min(room, payload.size() - offset);
    d.insert(d.end(), payload.begin() + static_cast<std::ptrdiff_t>(offset),
             payload.begin() + static_cast<std::ptrdiff_t>(offset + len));
    offset += len;
    out.push_back(d);
  }
  return out;
}

struct Got {
  std::string channel, payload;
  bool operator==(const Got& o) const { return channel == o.channel && payload == o.payload; }
};

class Assembler {
 public:
  explicit Assembler(std::set<std::string> wanted = {"A", "B", "MRVS_X_CAPTURE"})
      : wanted_(std::move(wanted)), a_([this](const char* ch) { return wanted_.count(ch) > 0; }) {}
  // Every message that the datagrams complete.
  std::vector<Got> Feed(uint64_t sender, const std::vector<Datagram>& ds) {
    std::vector<Got> out;
    for (const Datagram& d : ds) {
      DatagramAssembler::Message m;
      if (a_.Add(sender, d.data(), d.size(), &m))
        out.push_back({m.channel, std::string(reinterpret_cast<const char*>(m.data), m.size)});
    }
    return out;
  }
  DatagramAssembler& get() { return a_; }

 private:
  std::set<std::string> wanted_;
  DatagramAssembler a_;
};

std::string Bytes(size_t n, unsigned seed) {
  std::mt19937 g(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(g());  // NULs included: the payload is binary
  return s;
}

TEST(DatagramAssembler, AShortMessageIsItsChannelAndPayload) {
  Assembler a;
  const std::string p = Bytes(300, 1);
  EXPECT_EQ(a.Feed(1, LcmDatagrams(7, "A", p)), (std::vector<Got>{{"A", p}}));
  EXPECT_EQ(a.Feed(1, LcmDatagrams(8, "B", "")), (std::vector<Got>{{"B", ""}}));  // an empty payload
  EXPECT_TRUE(a.Feed(1, LcmDatagrams(9, "C", p)).empty());                        // not wanted
  EXPECT_EQ(a.get().malformed(), 0);
}

TEST(DatagramAssembler, FragmentsMakeTheMessageInAnyOrderAfterTheFirst) {
  Assembler a;
  const std::string p = Bytes(1000, 2);
  std::vector<Datagram> ds = LcmDatagrams(3, "MRVS_X_CAPTURE", p, 64, 64);
  ASSERT_EQ(ds.size(), 16u);  // 14 + 1 + 1000 bytes in fragments of 64
  std::mt19937 g(5);
  std::shuffle(ds.begin() + 1, ds.end(), g);
  const std::vector<Got> got = a.Feed(9, ds);
  EXPECT_EQ(got, (std::vector<Got>{{"MRVS_X_CAPTURE", p}}));
  EXPECT_EQ(a.get().unfinished(), 0u);
  // LCM's own fragment size: a message of 200 000 bytes in four datagrams.
  const std::string big = Bytes(200000, 3);
  const std::vector<Datagram> lcm = LcmDatagrams(4, "A", big);
  ASSERT_EQ(lcm.size(), 4u);
  EXPECT_EQ(a.Feed(9, lcm), (std::vector<Got>{{"A", big}}));
}

TEST(DatagramAssembler, RepeatedFragmentsCountOnce) {
  Assembler a;
  const std::string p = Bytes(200, 4);
  std::vector<Datagram> ds = LcmDatagrams(1, "A", p, 50, 50);
  std::vector<Datagram> twice = {ds[0], ds[1], ds[1], ds[2], ds[2]};
  EXPECT_TRUE(a.Feed(1, twice).empty());  // fragments 3 and 4 still missing
  EXPECT_EQ(a.Feed(1, {ds[3], ds[4]}), (std::vector<Got>{{"A", p}}));
}

TEST(DatagramAssembler, SendersAreKeptApartAndANewMessageEndsTheUnfinishedOne) {
  Assembler a;
  const std::string p1 = Bytes(300, 5), p2 = Bytes(300, 6), p3 = Bytes(300, 7);
  const std::vector<Datagram> m1 = LcmDatagrams(10, "A", p1, 100, 100);
  const std::vector<Datagram> m2 = LcmDatagrams(10, "B", p2, 100, 100);  // same seqno, another sender
  const std::vector<Datagram> m3 = LcmDatagrams(11, "A", p3, 100, 100);
  std::vector<Got> got;
  for (size_t k = 0; k < m1.size(); ++k) {  // interleaved
    for (const Got& g : a.Feed(1, {m1[k]})) got.push_back(g);
    for (const Got& g : a.Feed(2, {m2[k]})) got.push_back(g);
  }
  EXPECT_EQ(got, (std::vector<Got>{{"A", p1}, {"B", p2}}));
  // Sender 1's message 12 loses its last fragment; message 11 after it still arrives whole.
  std::vector<Datagram> lost = LcmDatagrams(12, "A", p1, 100, 100);
  lost.pop_back();
  EXPECT_TRUE(a.Feed(1, lost).empty());
  EXPECT_EQ(a.get().unfinished(), 1u);
  EXPECT_EQ(a.Feed(1, m3), (std::vector<Got>{{"A", p3}}));
  EXPECT_EQ(a.get().dropped_unfinished(), 1);
  EXPECT_EQ(a.get().unfinished(), 0u);
}

TEST(DatagramAssembler, FragmentsOfUnwantedChannelsAreNotKept) {
  Assembler a;
  const std::vector<Datagram> ds = LcmDatagrams(1, "C", Bytes(500, 8), 100, 100);
  EXPECT_TRUE(a.Feed(1, ds).empty());
  EXPECT_EQ(a.get().unfinished(), 0u);
  EXPECT_EQ(a.get().malformed(), 0);
}

TEST(DatagramAssembler, AtMostSoManyUnfinishedMessagesAreKept) {
  Assembler a;
  const std::string p = Bytes(300, 9);
  for (uint64_t s = 0; s < DatagramAssembler::kMaxUnfinished + 10; ++s)
    EXPECT_TRUE(a.Feed(s, {LcmDatagrams(1, "A", p, 100, 100)[0]}).empty());
  EXPECT_EQ(a.get().unfinished(), DatagramAssembler::kMaxUnfinished);
  EXPECT_EQ(a.get().dropped_unfinished(), 10);
  // The oldest were dropped; the newest finishes.
  const std::vector<Datagram> ds = LcmDatagrams(1, "A", p, 100, 100);
  EXPECT_EQ(a.Feed(DatagramAssembler::kMaxUnfinished + 9, {ds.begin() + 1, ds.end()}), (std::vector<Got>{{"A", p}}));
  EXPECT_TRUE(a.Feed(0, {ds.begin() + 1, ds.end()}).empty());
}

TEST(DatagramAssembler, WhatIsNotLcmsIsCountedAndDropped) {
  Assembler a;
  auto header = [](uint32_t magic, uint32_t size, uint32_t offset, uint16_t no, uint16_t count) {
    Datagram d;
    PutU32(&d, magic);
    PutU32(&d, 1);
    PutU32(&d, size);
    PutU32(&d, offset);
    PutU16(&d, no);
    PutU16(&d, count);
    return d;
  };
  Datagram no_nul = LcmDatagrams(1, "A", "")[0];
  no_nul.pop_back();                                                      // the channel's NUL
  Datagram long_channel = LcmDatagrams(1, std::string(64, 'A'), "x")[0];  // LCM's channels: 63 bytes at most
  Datagram first = header(0x4c433033, 10, 0, 0, 2);
  first.insert(first.end(), {'A', 0, 1, 2, 3});
  Datagram beyond = header(0x4c433033, 10, 8, 1, 2);
  beyond.insert(beyond.end(), {4, 5, 6, 7});  // bytes 8..11 of a message of 10
  const std::vector<Datagram> bad = {
      {1, 2, 3},                                 // shorter than a header
      {'L', 'C', '0', '4', 0, 0, 0, 1, 'A', 0},  // another magic
      no_nul,
      long_channel,
      header(0x4c433033, 10, 0, 0, 0),                // a message of no fragments
      header(0x4c433033, 10, 0, 2, 2),                // fragment 2 of 2
      header(0x4c433033, (1u << 22) + 1, 0, 0, 300),  // larger than any message kept
      {'L', 'C', '0', '3', 0, 0, 0, 1, 0, 0},         // a fragment's header cut short
      first,
      beyond,  // drops the message begun by `first`
  };
  EXPECT_TRUE(a.Feed(1, bad).empty());
  EXPECT_EQ(a.get().malformed(), 9);  // all but `first`
  EXPECT_EQ(a.get().unfinished(), 0u);
  // Sound messages after all that.
  EXPECT_EQ(a.Feed(1, LcmDatagrams(2, "A", "ok")), (std::vector<Got>{{"A", "ok"}}));
}

// Classic BPF as the kernel runs a socket filter (the instructions the filters use): the packet is the
// UDP header and the datagram; a load past its end drops it.
uint32_t RunFilter(const std::vector<sock_filter>& prog, const Datagram& datagram) {
  Datagram packet(8, 0);  // a UDP header
  packet.insert(packet.end(), datagram.begin(), datagram.end());
  uint32_t a = 0, x = 0;
  for (size_t pc = 0; pc < prog.size(); ++pc) {
    const sock_filter& i = prog[pc];
    switch (i.code) {
      case BPF_LD | BPF_W | BPF_ABS:
      case BPF_LD | BPF_H | BPF_ABS:
      case BPF_LD | BPF_B | BPF_ABS:
      case BPF_LD | BPF_W | BPF_IND:
      case BPF_LD | BPF_H | BPF_IND:
      case BPF_LD | BPF_B | BPF_IND: {
        const size_t at = BPF_MODE(i.code) == BPF_IND ? x + i.k : i.k;
        const size_t width = BPF_SIZE(i.code) == BPF_W ? 4 : BPF_SIZE(i.code) == BPF_H ? 2 : 1;
        if (at + width > packet.size()) return 0;
        a = 0;
        for (size_t b = 0; b < width; ++b) a = (a << 8) | packet[at + b];
        break;
      }
      case BPF_LD | BPF_W | BPF_LEN:
        a = static_cast<uint32_t>(packet.size());
        break;
      case BPF_LDX | BPF_W | BPF_IMM:
        x = i.k;
        break;
      case BPF_JMP | BPF_JGE | BPF_K:
        pc += a >= i.k ? i.jt : i.jf;
        break;
      case BPF_JMP | BPF_JEQ | BPF_K:
        pc += a == i.k ? i.jt : i.jf;
        break;
      case BPF_JMP | BPF_JA:
        pc += i.k;
        break;
      case BPF_RET | BPF_K:
        return i.k;
      default:
        ADD_FAILURE() << "instruction " << i.code << " at " << pc;
        return 0;
    }
  }
  ADD_FAILURE() << "the program ran past its end";
  return 0;
}

// Datagrams of every kind the filters must tell apart: short ones and fragments (first and later) on
// channels that are equal, longer, shorter or a prefix of another, cut at every length.
struct Case {
  Datagram d;
  bool is_short = false, first_fragment = false;
  std::string channel;  // with the NUL inside the datagram; "" when cut before it
};

std::vector<Case> Cases() {
  const std::vector<std::string> channels = {"MRVS_abc123_CAPTURE",
                                             "MRVS_abc123_CONTROL",
                                             "MRVS_abc123_",
                                             "MRVS_zz9_CAPTURE",
                                             "MRVS_CAMERA_CALL",
                                             "MRVS_CAMERA_OFFER",
                                             "MRVS_",
                                             "MRVS",
                                             "OTHER",
                                             "M",
                                             "MRVS_abc123_CAPTUR",
                                             "MRVS_abc123_CAPTUREX",
                                             std::string(63, 'M')};
  std::vector<Case> out;
  for (const std::string& c : channels) {
    for (int kind = 0; kind < 3; ++kind) {
      Datagram full;
      if (kind == 0) {
        full = LcmDatagrams(1, c, "payload")[0];
      } else {
        const std::vector<Datagram> f = LcmDatagrams(1, c, std::string(200, 'p'), 64, 64);
        full = kind == 1 ? f[0] : f[1];
      }
      const size_t header = kind == 0 ? 8 : 20;
      for (size_t len = 0; len <= full.size(); ++len) {
        Case k;
        k.d.assign(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(len));
        k.is_short = kind == 0 && len >= 8;
        k.first_fragment = kind == 1 && len >= 20;
        if (kind != 2 && len >= header + c.size() + 1) k.channel = c;
        out.push_back(k);
      }
    }
  }
  Datagram later = LcmDatagrams(1, "A", std::string(200, 'p'), 64, 64)[2];
  later[0] = 'X';  // another magic
  out.push_back({later, false, false, ""});
  return out;
}

bool IsLaterFragment(const Datagram& d) {
  return d.size() >= 20 && d[0] == 'L' && d[1] == 'C' && d[2] == '0' && d[3] == '3' && (d[16] | d[17]) != 0;
}

TEST(SocketFilters, TheChannelFilterKeepsTheChannelsAndLaterFragments) {
  const std::set<std::string> wanted = {"MRVS_abc123_CAPTURE", "MRVS_abc123_CONTROL", "M"};
  const auto prog = ChannelFilter({wanted.begin(), wanted.end()});
  EXPECT_LE(prog.size(), size_t{BPF_MAXINSNS});
  int kept = 0;
  for (const Case& k : Cases()) {
    const bool keep = IsLaterFragment(k.d) || ((k.is_short || k.first_fragment) && wanted.count(k.channel) > 0);
    const uint32_t r = RunFilter(prog, k.d);
    EXPECT_EQ(r != 0, keep) << "channel '" << k.channel << "', " << k.d.size() << " bytes";
    if (r != 0) {
      EXPECT_EQ(r, 0xffffffffu);  // kept whole
    }
    kept += keep;
  }
  EXPECT_GT(kept, 6);
  // No channel: only later fragments.
  for (const Case& k : Cases()) EXPECT_EQ(RunFilter(ChannelFilter({}), k.d) != 0, IsLaterFragment(k.d));
}

TEST(SocketFilters, ThePrefixFilterKeepsOtherRunsChannels) {
  const auto prog = PrefixFilter("MRVS_", "MRVS_abc123_", {"MRVS_CAMERA_CALL", "MRVS_CAMERA_OFFER"});
  const auto all = PrefixFilter("MRVS_", "", {});
  int kept = 0;
  for (const Case& k : Cases()) {
    // Named, and long enough to hold the run's prefix where the channel starts (shorter ones are dropped:
    // the comparison reads past their end; no message of the project is so short).
    const size_t channel_at = k.is_short ? 8 : 20;
    const bool named = (k.is_short || k.first_fragment) && !k.channel.empty() && k.d.size() >= channel_at + 12;
    const bool project = named && k.channel.rfind("MRVS_", 0) == 0;
    const bool keep = project && k.channel.rfind("MRVS_abc123_", 0) != 0 && k.channel != "MRVS_CAMERA_CALL" &&
                      k.channel != "MRVS_CAMERA_OFFER";
    // (A datagram cut inside its channel's name is not checked: the filter reads only the prefixes.)
    const uint32_t r = RunFilter(prog, k.d);
    if (named) {
      EXPECT_EQ(r != 0, keep) << "channel '" << k.channel << "', " << k.d.size() << " bytes";
      EXPECT_EQ(RunFilter(all, k.d) != 0, project) << k.channel;
    }
    if (IsLaterFragment(k.d)) {
      EXPECT_EQ(r, 0u);
    }
    kept += keep;
  }
  EXPECT_GT(kept, 6);
}

TEST(ParseUdpmUrl, GroupPortAndReceiveBuffer) {
  UdpmAddress a;
  ASSERT_TRUE(ParseUdpmUrl("udpm://239.1.2.3:9999?ttl=1&recv_buf_size=2097152", &a));
  EXPECT_EQ(a.group, "239.1.2.3");
  EXPECT_EQ(a.port, 9999);
  EXPECT_EQ(a.recv_buf_size, 2097152);
  ASSERT_TRUE(ParseUdpmUrl("udpm://239.1.2.4", &a));
  EXPECT_EQ(a.group, "239.1.2.4");
  EXPECT_EQ(a.port, 7667);
  EXPECT_EQ(a.recv_buf_size, 0);
  ASSERT_TRUE(ParseUdpmUrl("udpm://", &a));  // liblcm's default group and port
  EXPECT_EQ(a.group, "239.255.76.67");
  EXPECT_EQ(a.port, 7667);
  a.port = 1;
  EXPECT_FALSE(ParseUdpmUrl("memq://", &a));
  EXPECT_EQ(a.port, 1);  // untouched
  const test::ScopedEnv url("LCM_DEFAULT_URL", "udpm://239.9.9.9:7001?ttl=0");
  ASSERT_TRUE(ParseUdpmUrl("", &a));
  EXPECT_EQ(a.group, "239.9.9.9");
  EXPECT_EQ(a.port, 7001);
}

}  // namespace
}  // namespace mrvs::messaging
