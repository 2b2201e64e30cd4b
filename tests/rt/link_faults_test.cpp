// The packet fault injector on its own: what reaches the wire, by tick and by run-time switch.
#include "hydrosteer/rt/link_faults.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

using Datagram = std::vector<std::uint8_t>;

Datagram packet(std::uint8_t id) {
  Datagram d(kWireSizeOf<CommandPayload>, 0);
  d[0] = id;
  return d;
}

struct Wire {
  std::vector<Datagram> sent;
  bool operator()(std::span<const std::uint8_t> d) noexcept {
    sent.emplace_back(d.begin(), d.end());
    return true;
  }
};

TEST(LinkFaults, TickScheduleDropsCorruptsReplaysAndDelays) {
  LinkFaultSpec spec;
  spec.loss_start_tick = 2;
  spec.loss_ticks = 2;
  spec.corrupt_tick = 5;
  spec.replay_tick = 7;
  spec.delay_tick = 9;
  spec.delay_s = 1e-3;
  validate(spec, 1e-3);
  FaultyTransmitter tx(spec);
  Wire wire;
  for (std::uint8_t k = 0; k < 12; ++k) {
    ASSERT_TRUE(tx.send(k, packet(k), std::int64_t{k} * 1'000'000, std::ref(wire)));
  }
  std::vector<int> ids;
  for (const auto& d : wire.sent) ids.push_back(d[0]);
  // 2, 3 dropped; 7 then the replay of 6; 9 held 1 ms and sent with 10 (in order).
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 4, 5, 6, 7, 6, 8, 9, 10, 11}));
  const auto corrupted = std::find_if(wire.sent.begin(), wire.sent.end(),
                                      [](const Datagram& d) { return d[0] == 5; });
  EXPECT_EQ((*corrupted)[PacketHeader::kWireSize], 1u);  // one ciphertext bit flipped
  EXPECT_EQ(tx.counters().dropped, 2u);
  EXPECT_EQ(tx.counters().corrupted, 1u);
  EXPECT_EQ(tx.counters().replayed, 1u);
  EXPECT_EQ(tx.counters().delayed, 1u);
}

TEST(LinkFaults, RunTimeSwitchesActOnTheNextDatagrams) {
  FaultyTransmitter tx;
  Wire wire;
  std::int64_t now = 0;
  const auto send = [&](std::uint8_t id) { (void)tx.send(id, packet(id), now++, std::ref(wire)); };
  send(0);
  tx.set_drop(true);
  send(1);
  tx.set_drop(false);
  tx.replay_next();
  send(2);  // then the previous datagram offered, 1 (dropped on the wire then, replayed now)
  tx.set_hold(true);
  send(3);
  send(4);
  EXPECT_EQ(wire.sent.size(), 3u);
  tx.set_hold(false);
  (void)tx.flush(now, std::ref(wire));
  std::vector<int> ids;
  for (const auto& d : wire.sent) ids.push_back(d[0]);
  EXPECT_EQ(ids, (std::vector<int>{0, 2, 1, 3, 4}));
}

TEST(LinkFaults, SendingAllocatesNothingAndValidationNamesTheKey) {
  FaultyTransmitter tx(LinkFaultSpec{1, 3, 5, 6, 8, 0.002});
  std::array<std::uint8_t, kMaxWireSize> bytes{};
  std::size_t sent = 0;
  {
    hydrosteer::testing::AllocationScope scope;
    for (int k = 0; k < 20; ++k) {
      (void)tx.send(k, bytes, k * 1'000'000, [&](std::span<const std::uint8_t>) noexcept {
        ++sent;
        return true;
      });
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_GT(sent, 0u);
  try {
    validate(LinkFaultSpec{-1, 0, -1, 0, -1, 0.0}, 1e-3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("replay_packet_tick"), std::string::npos);
  }
  EXPECT_THROW(validate(LinkFaultSpec{-1, 0, -1, -1, 3, 10.0}, 1e-3), std::invalid_argument);
}

TEST(LinkFaults, RandomLossIsReproducibleAtItsRateAndSparesTheHandshakesTick) {
  LinkFaultSpec spec;
  spec.loss_probability = 0.01;
  spec.loss_seed = 22;
  std::int64_t lost = 0;
  for (std::int64_t k = 0; k < 100000; ++k) {
    const bool a = spec.randomly_lost(k);
    EXPECT_EQ(a, spec.randomly_lost(k));  // the same every time
    lost += a ? 1 : 0;
  }
  // 1 % of 100000: 1000, binomial sd 31.5; 5 sd either side.
  EXPECT_NEAR(static_cast<double>(lost), 1000.0, 160.0);
  EXPECT_FALSE(spec.randomly_lost(0));  // tick 0 answers the handshake
  LinkFaultSpec other = spec;
  other.loss_seed = 23;
  std::int64_t same = 0;
  for (std::int64_t k = 1; k < 100000; ++k) same += spec.randomly_lost(k) && other.randomly_lost(k);
  EXPECT_LT(same, 40);  // independent seeds: about 10 common drops expected
  EXPECT_THROW(validate(LinkFaultSpec{.loss_probability = 1.0}, 1e-3), std::invalid_argument);
  EXPECT_THROW(validate(LinkFaultSpec{.loss_probability = -0.1}, 1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::rt
