// The packet layout: explicit little-endian fields at fixed offsets, doubles bit-exact, and
// decoders that refuse what no encoder produces.
#include "hydrosteer/rt/packet.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

namespace hydrosteer::rt {
namespace {

TEST(Packet, HeaderFieldsSitAtTheDocumentedLittleEndianOffsets) {
  PacketHeader h;
  h.type = PacketType::kCommand;
  h.sender_session = 0x0102030405060708ull;
  h.receiver_session = 0x1112131415161718ull;
  h.sequence = 0x2122232425262728ull;
  std::array<std::uint8_t, PacketHeader::kWireSize> bytes{};
  encode(h, bytes);
  EXPECT_EQ(bytes[0], 'H');
  EXPECT_EQ(bytes[1], 'S');
  EXPECT_EQ(bytes[2], 'T');
  EXPECT_EQ(bytes[3], 'L');
  EXPECT_EQ(bytes[4], kProtocolVersion);
  EXPECT_EQ(bytes[5], 0);
  EXPECT_EQ(bytes[6], static_cast<std::uint8_t>(PacketType::kCommand));
  EXPECT_EQ(bytes[7], 0);
  EXPECT_EQ(bytes[8], 0x08);   // least significant byte first
  EXPECT_EQ(bytes[15], 0x01);
  EXPECT_EQ(bytes[16], 0x18);
  EXPECT_EQ(bytes[24], 0x28);
  EXPECT_EQ(bytes[31], 0x21);
  const auto back = decode_header(bytes);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->type, PacketType::kCommand);
  EXPECT_EQ(back->sender_session, h.sender_session);
  EXPECT_EQ(back->receiver_session, h.receiver_session);
  EXPECT_EQ(back->sequence, h.sequence);
}

TEST(Packet, HeaderDecoderRefusesWrongMagicVersionTypeOrShortInput) {
  std::array<std::uint8_t, PacketHeader::kWireSize> good{};
  encode(PacketHeader{}, good);
  ASSERT_TRUE(decode_header(good));
  for (const std::size_t at : {0u, 4u, 6u, 7u}) {
    auto bad = good;
    bad[at] ^= 0x40u;
    EXPECT_FALSE(decode_header(bad)) << "byte " << at;
  }
  auto unknown_type = good;
  unknown_type[6] = 9;
  EXPECT_FALSE(decode_header(unknown_type));
  EXPECT_FALSE(decode_header(std::span<const std::uint8_t>(good.data(), good.size() - 1)));
}

TEST(Packet, MeasurementRoundTripsBitExactIncludingNaNAndSignedZero) {
  MeasurementPayload m;
  m.tick = 123456789012;
  m.plant_send_time_ns = -5;
  m.echoed_command_time_ns = 77;
  m.echoed_command_hold_ns = 3;
  m.plant_flags = kPlantCommandMissed | kPlantRunComplete;
  m.time_s = 0.1 + 0.2;  // not exactly representable: must survive bit for bit
  m.position_m = -0.0;
  m.pressure1_Pa = std::numeric_limits<double>::quiet_NaN();
  m.pressure2_Pa = std::numeric_limits<double>::denorm_min();
  m.true_velocity_m_per_s = std::numeric_limits<double>::infinity();
  m.true_acceleration_m_per_s2 = -1.0 / 3.0;
  for (std::size_t i = 0; i < m.true_state.size(); ++i) m.true_state[i] = std::sqrt(2.0) * double(i);
  m.external_force_N = 1e300;
  m.external_force_rate_N_per_s = -1e-300;
  m.applied_voltage_V = 9.99755859375;
  std::array<std::uint8_t, MeasurementPayload::kWireSize> bytes{};
  encode(m, bytes);
  const auto back = decode_measurement(bytes);
  ASSERT_TRUE(back);
  const auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  EXPECT_EQ(back->tick, m.tick);
  EXPECT_EQ(back->plant_send_time_ns, m.plant_send_time_ns);
  EXPECT_EQ(back->echoed_command_time_ns, m.echoed_command_time_ns);
  EXPECT_EQ(back->echoed_command_hold_ns, m.echoed_command_hold_ns);
  EXPECT_EQ(back->plant_flags, m.plant_flags);
  EXPECT_TRUE(same_bits(back->time_s, m.time_s));
  EXPECT_TRUE(same_bits(back->position_m, m.position_m));
  EXPECT_TRUE(same_bits(back->pressure1_Pa, m.pressure1_Pa));
  EXPECT_TRUE(same_bits(back->pressure2_Pa, m.pressure2_Pa));
  EXPECT_TRUE(same_bits(back->true_velocity_m_per_s, m.true_velocity_m_per_s));
  EXPECT_TRUE(same_bits(back->true_acceleration_m_per_s2, m.true_acceleration_m_per_s2));
  for (std::size_t i = 0; i < m.true_state.size(); ++i) {
    EXPECT_TRUE(same_bits(back->true_state[i], m.true_state[i]));
  }
  EXPECT_TRUE(same_bits(back->external_force_N, m.external_force_N));
  EXPECT_TRUE(same_bits(back->external_force_rate_N_per_s, m.external_force_rate_N_per_s));
  EXPECT_TRUE(same_bits(back->applied_voltage_V, m.applied_voltage_V));
  // time_s is the first double, after 5 integer fields (8+8+8+8+4+4 = 40 bytes).
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(m.time_s);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(bytes[40 + i], static_cast<std::uint8_t>(bits >> (8 * i)));
}

TEST(Packet, CommandAndHelloRoundTripAndRefuseWrongSizesAndModes) {
  CommandPayload c;
  c.tick = 42;
  c.controller_send_time_ns = 99;
  c.echoed_measurement_tick = 41;
  c.voltage_V = -3.25;
  std::array<std::uint8_t, CommandPayload::kWireSize> cb{};
  encode(c, cb);
  const auto cback = decode_command(cb);
  ASSERT_TRUE(cback);
  EXPECT_EQ(cback->tick, 42);
  EXPECT_EQ(cback->echoed_measurement_tick, 41);
  EXPECT_EQ(cback->voltage_V, -3.25);
  EXPECT_FALSE(decode_command(std::span<const std::uint8_t>(cb.data(), cb.size() - 1)));

  HelloPayload h{HilMode::kLockstep, 1'000'000, 6000};
  std::array<std::uint8_t, HelloPayload::kWireSize> hb{};
  encode(h, hb);
  const auto hback = decode_hello(hb);
  ASSERT_TRUE(hback);
  EXPECT_EQ(hback->mode, HilMode::kLockstep);
  EXPECT_EQ(hback->control_period_ns, 1'000'000);
  EXPECT_EQ(hback->period_count, 6000);
  hb[0] = 7;  // no such mode
  EXPECT_FALSE(decode_hello(hb));
}

TEST(Packet, HandshakePayloadsAndTheCommandsLatenessRoundTrip) {
  HelloPayload h{HilMode::kFree, 1'000'000, 6000};
  for (std::size_t i = 0; i < h.controller_nonce.size(); ++i) h.controller_nonce[i] = static_cast<std::uint8_t>(i + 1);
  std::array<std::uint8_t, HelloPayload::kWireSize> hb{};
  encode(h, hb);
  EXPECT_EQ(hb[24], 1);  // the nonce follows the three fields, byte for byte
  EXPECT_EQ(decode_hello(hb)->controller_nonce, h.controller_nonce);
  ChallengePayload c{h.controller_nonce, {}};
  c.plant_nonce[15] = 0xEE;
  std::array<std::uint8_t, ChallengePayload::kWireSize> cb{};
  encode(c, cb);
  EXPECT_EQ(cb[31], 0xEE);
  const auto cback = decode_challenge(cb);
  ASSERT_TRUE(cback);
  EXPECT_EQ(cback->controller_nonce, c.controller_nonce);
  EXPECT_EQ(cback->plant_nonce, c.plant_nonce);
  EXPECT_FALSE(decode_challenge(std::span<const std::uint8_t>(cb.data(), cb.size() - 1)));
  ConfirmPayload f{c.controller_nonce, c.plant_nonce};
  std::array<std::uint8_t, ConfirmPayload::kWireSize> fb{};
  encode(f, fb);
  EXPECT_EQ(decode_confirm(fb)->plant_nonce, c.plant_nonce);
  CommandPayload command;
  command.send_lateness_ns = -12345;
  std::array<std::uint8_t, CommandPayload::kWireSize> b{};
  encode(command, b);
  EXPECT_EQ(decode_command(b)->send_lateness_ns, -12345);
  EXPECT_EQ(kWireSizeOf<HelloPayload>, 88u);
  EXPECT_EQ(kWireSizeOf<ChallengePayload>, 80u);
  EXPECT_EQ(kWireSizeOf<ConfirmPayload>, 80u);
  EXPECT_EQ(kWireSizeOf<CommandPayload>, 96u);
}

}  // namespace
}  // namespace hydrosteer::rt
