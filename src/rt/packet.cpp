#include "hydrosteer/rt/packet.hpp"

namespace hydrosteer::rt {

namespace {

/// Appends little-endian integers and doubles (their IEEE-754 bits) to a fixed buffer.
class LittleEndianWriter {
 public:
  explicit LittleEndianWriter(std::span<std::uint8_t> out) noexcept : out_(out) {}
  void u8(std::uint8_t v) noexcept { out_[at_++] = v; }
  void u16(std::uint16_t v) noexcept { bytes(v, 2); }
  void u32(std::uint32_t v) noexcept { bytes(v, 4); }
  void u64(std::uint64_t v) noexcept { bytes(v, 8); }
  void i64(std::int64_t v) noexcept { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) noexcept { u64(std::bit_cast<std::uint64_t>(v)); }
  void bytes16(const HandshakeNonce& v) noexcept {
    for (const std::uint8_t b : v) out_[at_++] = b;
  }
  void zeros(std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) out_[at_++] = 0;
  }
  [[nodiscard]] std::size_t written() const noexcept { return at_; }

 private:
  void bytes(std::uint64_t v, int n) noexcept {
    for (int i = 0; i < n; ++i) out_[at_++] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::span<std::uint8_t> out_;
  std::size_t at_ = 0;
};

class LittleEndianReader {
 public:
  explicit LittleEndianReader(std::span<const std::uint8_t> in) noexcept : in_(in) {}
  std::uint8_t u8() noexcept { return in_[at_++]; }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(bytes(2)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(bytes(4)); }
  std::uint64_t u64() noexcept { return bytes(8); }
  std::int64_t i64() noexcept { return static_cast<std::int64_t>(u64()); }
  double f64() noexcept { return std::bit_cast<double>(u64()); }
  void skip(std::size_t n) noexcept { at_ += n; }
  HandshakeNonce bytes16() noexcept {
    HandshakeNonce v{};
    for (std::uint8_t& b : v) b = in_[at_++];
    return v;
  }

 private:
  std::uint64_t bytes(int n) noexcept {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(in_[at_++]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t at_ = 0;
};

[[nodiscard]] bool known_type(std::uint8_t t) noexcept {
  return t >= static_cast<std::uint8_t>(PacketType::kHello) &&
         t <= static_cast<std::uint8_t>(PacketType::kConfirm);
}

}  // namespace

void encode(const PacketHeader& h, std::span<std::uint8_t, PacketHeader::kWireSize> out) noexcept {
  LittleEndianWriter w(out);
  w.u32(h.magic);
  w.u16(h.version);
  w.u8(static_cast<std::uint8_t>(h.type));
  w.u8(h.reserved);
  w.u64(h.sender_session);
  w.u64(h.receiver_session);
  w.u64(h.sequence);
}

std::optional<PacketHeader> decode_header(std::span<const std::uint8_t> in) noexcept {
  if (in.size() < PacketHeader::kWireSize) return std::nullopt;
  LittleEndianReader r(in);
  PacketHeader h;
  h.magic = r.u32();
  h.version = r.u16();
  const std::uint8_t type = r.u8();
  h.reserved = r.u8();
  h.sender_session = r.u64();
  h.receiver_session = r.u64();
  h.sequence = r.u64();
  if (h.magic != kPacketMagic || h.version != kProtocolVersion || !known_type(type) ||
      h.reserved != 0) {
    return std::nullopt;
  }
  h.type = static_cast<PacketType>(type);
  return h;
}

void encode(const HelloPayload& p, std::span<std::uint8_t, HelloPayload::kWireSize> out) noexcept {
  LittleEndianWriter w(out);
  w.u8(static_cast<std::uint8_t>(p.mode));
  w.zeros(7);
  w.i64(p.control_period_ns);
  w.i64(p.period_count);
  w.bytes16(p.controller_nonce);
}

void encode(const ChallengePayload& p,
            std::span<std::uint8_t, ChallengePayload::kWireSize> out) noexcept {
  LittleEndianWriter w(out);
  w.bytes16(p.controller_nonce);
  w.bytes16(p.plant_nonce);
}

void encode(const ConfirmPayload& p, std::span<std::uint8_t, ConfirmPayload::kWireSize> out) noexcept {
  LittleEndianWriter w(out);
  w.bytes16(p.controller_nonce);
  w.bytes16(p.plant_nonce);
}

void encode(const MeasurementPayload& p,
            std::span<std::uint8_t, MeasurementPayload::kWireSize> out) noexcept {
  LittleEndianWriter w(out);
  w.i64(p.tick);
  w.i64(p.plant_send_time_ns);
  w.i64(p.echoed_command_time_ns);
  w.i64(p.echoed_command_hold_ns);
  w.u32(p.plant_flags);
  w.u32(p.reserved);
  for (const double v : {p.time_s, p.position_m, p.pressure1_Pa, p.pressure2_Pa,
                         p.true_velocity_m_per_s, p.true_acceleration_m_per_s2}) {
    w.f64(v);
  }
  for (const double v : p.true_state) w.f64(v);
  w.f64(p.external_force_N);
  w.f64(p.external_force_rate_N_per_s);
  w.f64(p.applied_voltage_V);
  for (const double v : p.earlier_applied_V) w.f64(v);
}

void encode(const CommandPayload& p, std::span<std::uint8_t, CommandPayload::kWireSize> out) noexcept {
  LittleEndianWriter w(out);
  w.i64(p.tick);
  w.i64(p.controller_send_time_ns);
  w.i64(p.echoed_measurement_tick);
  w.u32(p.controller_flags);
  w.u32(p.reserved);
  w.f64(p.voltage_V);
  w.i64(p.send_lateness_ns);
}

std::optional<HelloPayload> decode_hello(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != HelloPayload::kWireSize) return std::nullopt;
  LittleEndianReader r(in);
  HelloPayload p;
  const std::uint8_t mode = r.u8();
  if (mode > static_cast<std::uint8_t>(HilMode::kLockstep)) return std::nullopt;
  p.mode = static_cast<HilMode>(mode);
  r.skip(7);
  p.control_period_ns = r.i64();
  p.period_count = r.i64();
  p.controller_nonce = r.bytes16();
  return p;
}

std::optional<ChallengePayload> decode_challenge(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != ChallengePayload::kWireSize) return std::nullopt;
  LittleEndianReader r(in);
  ChallengePayload p;
  p.controller_nonce = r.bytes16();
  p.plant_nonce = r.bytes16();
  return p;
}

std::optional<ConfirmPayload> decode_confirm(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != ConfirmPayload::kWireSize) return std::nullopt;
  LittleEndianReader r(in);
  ConfirmPayload p;
  p.controller_nonce = r.bytes16();
  p.plant_nonce = r.bytes16();
  return p;
}

std::optional<MeasurementPayload> decode_measurement(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != MeasurementPayload::kWireSize) return std::nullopt;
  LittleEndianReader r(in);
  MeasurementPayload p;
  p.tick = r.i64();
  p.plant_send_time_ns = r.i64();
  p.echoed_command_time_ns = r.i64();
  p.echoed_command_hold_ns = r.i64();
  p.plant_flags = r.u32();
  p.reserved = r.u32();
  p.time_s = r.f64();
  p.position_m = r.f64();
  p.pressure1_Pa = r.f64();
  p.pressure2_Pa = r.f64();
  p.true_velocity_m_per_s = r.f64();
  p.true_acceleration_m_per_s2 = r.f64();
  for (double& v : p.true_state) v = r.f64();
  p.external_force_N = r.f64();
  p.external_force_rate_N_per_s = r.f64();
  p.applied_voltage_V = r.f64();
  for (double& v : p.earlier_applied_V) v = r.f64();
  return p;
}

std::optional<CommandPayload> decode_command(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != CommandPayload::kWireSize) return std::nullopt;
  LittleEndianReader r(in);
  CommandPayload p;
  p.tick = r.i64();
  p.controller_send_time_ns = r.i64();
  p.echoed_measurement_tick = r.i64();
  p.controller_flags = r.u32();
  p.reserved = r.u32();
  p.voltage_V = r.f64();
  p.send_lateness_ns = r.i64();
  return p;
}

}  // namespace hydrosteer::rt
