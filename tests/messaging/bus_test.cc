#include "mrvs/messaging/bus.h"

#include <gtest/gtest.h>

#include "mrvs/common/error.h"
#include "mrvs/messaging/messages.h"

namespace mrvs::messaging {
namespace {

// memq:// delivers within one LCM instance: publish and receive on the same Bus.
TEST(Bus, TypedRoundTripOnMemq) {
  Bus bus("memq://");
  std::vector<lcmt_mrvs_capture_request> got;
  bus.Subscribe<lcmt_mrvs_capture_request>(kCaptureChannel, [&](const lcmt_mrvs_capture_request& m) { got.push_back(m); });
  lcmt_mrvs_capture_request r{};
  r.seq = 7;
  r.t_sec = 0.28;
  r.p_WC_m[0] = 0.3;
  r.theta_rad = 1.9;
  bus.Publish(kCaptureChannel, r);
  EXPECT_TRUE(bus.HandleFor(100));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].seq, 7);
  EXPECT_EQ(got[0].t_sec, 0.28);
  EXPECT_EQ(got[0].p_WC_m[0], 0.3);
  EXPECT_FALSE(bus.HandleFor(10));  // nothing else queued
  EXPECT_EQ(bus.bad_messages(), 0);
}

TEST(Bus, UndecodableMessagesAreCountedAndIgnored) {
  Bus bus("memq://");
  int good = 0;
  bus.Subscribe<lcmt_mrvs_feature>(kFeatureChannel, [&](const lcmt_mrvs_feature&) { ++good; });
  const uint8_t junk[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  bus.PublishRaw(kFeatureChannel, junk, sizeof(junk));          // random bytes
  bus.Publish(kFeatureChannel, lcmt_mrvs_arm_state{});           // wrong type (fingerprint differs)
  lcmt_mrvs_feature f{};
  f.reason = "x";
  std::vector<uint8_t> buf(static_cast<size_t>(f.getEncodedSize()));
  f.encode(buf.data(), 0, static_cast<int>(buf.size()));
  bus.PublishRaw(kFeatureChannel, buf.data(), static_cast<int>(buf.size()) - 3);  // truncated
  bus.PublishRaw(kFeatureChannel, buf.data(), static_cast<int>(buf.size()));      // good
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(bus.HandleFor(100));
  EXPECT_EQ(good, 1);
  EXPECT_EQ(bus.bad_messages(), 3);
  EXPECT_EQ(bus.last_bad_message(), "MRVS_FEATURE (" + std::to_string(buf.size() - 3) + " bytes)");
}

TEST(Bus, BadUrlIsARunError) { EXPECT_THROW(Bus("nonsense://x"), RunError); }

}  // namespace
}  // namespace mrvs::messaging
