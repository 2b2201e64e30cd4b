#pragma once
/// \file
/// The HIL link's packets: fixed layout, versioned, explicit little-endian serialisation (never
/// a memcpy of a struct, so padding, alignment and host byte order never reach the wire).
///
/// On the wire every packet is
///
///     header (32 bytes, in clear, authenticated)  |  payload (encrypted)  |  tag (16 bytes)
///
/// header, little-endian:
///     offset  size  field
///          0     4  magic            "HSTL" (0x4C545348 read as little-endian u32)
///          4     2  version          kProtocolVersion
///          6     1  type             PacketType
///          7     1  reserved         0
///          8     8  sender_session   random per session of the sender (never 0)
///         16     8  receiver_session the peer's session as the sender knows it (0 in a hello)
///         24     8  sequence         1, 2, 3, ... per sender and session, never reused
///
/// The payloads (all integers little-endian, doubles as their IEEE-754 bit pattern in a u64, so
/// they travel bit-exact):
///   Hello       (controller -> plant) mode, the control period and the number of periods the
///               controller will run, so both sides agree before the plant moves, and the
///               controller's fresh random nonce;
///   Challenge   (plant -> controller) the controller's nonce echoed and the plant's fresh
///               random nonce;
///   Confirm     (controller -> plant) both nonces: proves the controller holds the key now;
///   Measurement (plant -> controller) the tick, timestamps, the sensors and the plant's truth;
///   Command     (controller -> plant) the tick, timestamps, the valve command.
/// secure_link.hpp seals and opens them (the handshake, nonces, keys, replay rules).

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace hydrosteer::rt {

inline constexpr std::uint32_t kPacketMagic = 0x4C545348u;  // bytes 'H' 'S' 'T' 'L'
/// 2: the challenge-response handshake and per-session keys (docs/realtime.md, "HIL link:
/// security rules"); 1 accepted a replayed hello.
inline constexpr std::uint16_t kProtocolVersion = 2;

enum class PacketType : std::uint8_t {
  kHello = 1,
  kMeasurement = 2,
  kCommand = 3,
  kGoodbye = 4,  ///< the controller ends its session (payload: a Command with the final tick)
  kChallenge = 5,  ///< the plant's answer to a hello: its nonce, to be echoed (handshake)
  kConfirm = 6,    ///< the controller's answer to a challenge (handshake)
};

/// The handshake's random nonces (libsodium's CSPRNG), 128 bits each.
using HandshakeNonce = std::array<std::uint8_t, 16>;

enum class HilMode : std::uint8_t {
  kFree = 0,      ///< both sides keep their own clocks
  kLockstep = 1,  ///< the plant advances one control period per command
};

/// Flags the plant side raises in a measurement (fault injection, plant state).
enum PlantFlag : std::uint32_t {
  kPlantOk = 0,
  kPlantRunStopped = 1u << 0,     ///< the simulated plant stopped (non-finite / diverged)
  kPlantCommandMissed = 1u << 1,  ///< free mode: no fresh command for this period, last held
  kPlantInjectedFault = 1u << 2,  ///< a fault injector altered this packet or its timing
  kPlantRunComplete = 1u << 3,    ///< lockstep: the last instant of the run (no step after it)
};

struct PacketHeader {
  std::uint32_t magic = kPacketMagic;
  std::uint16_t version = kProtocolVersion;
  PacketType type = PacketType::kHello;
  std::uint8_t reserved = 0;
  std::uint64_t sender_session = 0;
  std::uint64_t receiver_session = 0;
  std::uint64_t sequence = 0;
  static constexpr std::size_t kWireSize = 32;
};

struct HelloPayload {
  HilMode mode = HilMode::kFree;
  std::int64_t control_period_ns = 1'000'000;
  std::int64_t period_count = 0;  ///< K: instants 0..K, as Simulator::period_count
  HandshakeNonce controller_nonce{};
  static constexpr std::size_t kWireSize = 24 + 16;
};

/// The plant's answer to a hello it would serve.
struct ChallengePayload {
  HandshakeNonce controller_nonce{};  ///< the hello's, echoed
  HandshakeNonce plant_nonce{};       ///< fresh for this challenge, kept by the plant
  static constexpr std::size_t kWireSize = 32;
};

/// The controller's answer to a challenge.
struct ConfirmPayload {
  HandshakeNonce controller_nonce{};
  HandshakeNonce plant_nonce{};  ///< the challenge's, echoed
  static constexpr std::size_t kWireSize = 32;
};

/// What the plant side measured at instant t_k, plus the simulated plant's truth (a rig
/// cannot know it; a log of a HIL run uses it to write the same trace as `simulate`).
struct MeasurementPayload {
  std::int64_t tick = 0;
  std::int64_t plant_send_time_ns = 0;     ///< CLOCK_MONOTONIC when the plant sent this
  std::int64_t echoed_command_time_ns = 0; ///< controller_send_time_ns of the last command used
  /// How long that command waited in the plant, from its arrival to this packet's send (free
  /// mode: up to one period, as the plant applies it at its own next tick; lockstep: the step).
  std::int64_t echoed_command_hold_ns = 0;
  std::uint32_t plant_flags = kPlantOk;
  std::uint32_t reserved = 0;
  double time_s = 0.0;  ///< t_k = k T_c on the plant's clock of ticks
  double position_m = 0.0;
  double pressure1_Pa = 0.0;
  double pressure2_Pa = 0.0;
  double true_velocity_m_per_s = 0.0;
  double true_acceleration_m_per_s2 = 0.0;
  std::array<double, 6> true_state{};  ///< model::PlantState at t_k (position .. spool velocity)
  double external_force_N = 0.0;
  double external_force_rate_N_per_s = 0.0;
  double applied_voltage_V = 0.0;  ///< the D/A output of the last command applied (0 before any)
  /// The D/A outputs over the three periods before that one (NaN before the run), so a
  /// controller that lost up to three measurements in a row still learns every period's.
  std::array<double, 3> earlier_applied_V{};
  static constexpr std::size_t kWireSize = 40 + 18 * 8;
};

struct CommandPayload {
  std::int64_t tick = 0;
  std::int64_t controller_send_time_ns = 0;   ///< CLOCK_MONOTONIC when the controller sent this
  std::int64_t echoed_measurement_tick = -1;  ///< the measurement the command was computed from
  std::uint32_t controller_flags = 0;
  std::uint32_t reserved = 0;
  double voltage_V = 0.0;
  /// How long after its tick's due time the command was sent (ns; the controller's clock). The
  /// free-running plant aligns its instants with the controller's ticks from it (plant_server.hpp).
  std::int64_t send_lateness_ns = 0;
  static constexpr std::size_t kWireSize = 48;
};

inline constexpr std::size_t kAuthTagSize = 16;

/// Bytes on the wire of a packet with payload P.
template <class P>
inline constexpr std::size_t kWireSizeOf = PacketHeader::kWireSize + P::kWireSize + kAuthTagSize;

/// The largest packet the link sends (receive buffers are this big plus one byte, so an
/// over-long datagram is seen as such, not silently cut).
inline constexpr std::size_t kMaxWireSize = kWireSizeOf<MeasurementPayload>;

static_assert(PacketHeader::kWireSize == 4 + 2 + 1 + 1 + 8 + 8 + 8);
static_assert(HelloPayload::kWireSize == 1 + 7 + 8 + 8 + 16);
static_assert(ChallengePayload::kWireSize == 16 + 16);
static_assert(ConfirmPayload::kWireSize == 16 + 16);
static_assert(MeasurementPayload::kWireSize == 8 + 8 + 8 + 8 + 4 + 4 + 8 * (6 + 6 + 3 + 3));
static_assert(CommandPayload::kWireSize == 8 + 8 + 8 + 4 + 4 + 8 + 8);
static_assert(kWireSizeOf<MeasurementPayload> == 232);
static_assert(kWireSizeOf<CommandPayload> == 96);
static_assert(kWireSizeOf<HelloPayload> == 88);
static_assert(kWireSizeOf<ChallengePayload> == 80);
static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "mixed-endian hosts are not supported");

/// The payload size a packet type carries.
[[nodiscard]] constexpr std::size_t payload_size(PacketType type) noexcept {
  switch (type) {
    case PacketType::kHello: return HelloPayload::kWireSize;
    case PacketType::kMeasurement: return MeasurementPayload::kWireSize;
    case PacketType::kCommand:
    case PacketType::kGoodbye: return CommandPayload::kWireSize;
    case PacketType::kChallenge: return ChallengePayload::kWireSize;
    case PacketType::kConfirm: return ConfirmPayload::kWireSize;
  }
  return 0;
}

// --- serialisation: noexcept, no allocation; a decoder returns nullopt for a wrong size or a
// --- value no encoder produces (unknown type, mode) -------------------------------------------

void encode(const PacketHeader& header, std::span<std::uint8_t, PacketHeader::kWireSize> out) noexcept;
[[nodiscard]] std::optional<PacketHeader> decode_header(std::span<const std::uint8_t> in) noexcept;

void encode(const HelloPayload& p, std::span<std::uint8_t, HelloPayload::kWireSize> out) noexcept;
void encode(const MeasurementPayload& p,
            std::span<std::uint8_t, MeasurementPayload::kWireSize> out) noexcept;
void encode(const CommandPayload& p, std::span<std::uint8_t, CommandPayload::kWireSize> out) noexcept;
void encode(const ChallengePayload& p,
            std::span<std::uint8_t, ChallengePayload::kWireSize> out) noexcept;
void encode(const ConfirmPayload& p, std::span<std::uint8_t, ConfirmPayload::kWireSize> out) noexcept;

[[nodiscard]] std::optional<HelloPayload> decode_hello(std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] std::optional<MeasurementPayload> decode_measurement(
    std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] std::optional<CommandPayload> decode_command(std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] std::optional<ChallengePayload> decode_challenge(
    std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] std::optional<ConfirmPayload> decode_confirm(std::span<const std::uint8_t> in) noexcept;

}  // namespace hydrosteer::rt
