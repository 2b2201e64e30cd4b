#pragma once
/// \file
/// The HIL link's authenticated encryption and its acceptance rules.
///
/// Cipher: libsodium's XChaCha20-Poly1305 (IETF) AEAD with the pre-shared key. The 32-byte
/// header is the associated data (authenticated, in clear); the payload is encrypted; the
/// 16-byte tag follows.
///
/// Nonce (24 bytes) = sender_session (8, LE) || receiver_session (8, LE) || sequence (8, LE),
/// all three taken from the header. It is never reused under one key because
///   - each side draws a fresh random 64-bit session number whenever it starts a session (the
///     controller at start-up, the plant for every hello it accepts), so the two directions and
///     any two sessions use different nonce spaces;
///   - the sequence number counts 1, 2, 3, ... per sender and session and never wraps (a link
///     refuses to send past 2^64 - 1).
///
/// A received datagram is applied only if every rule holds, checked in this order; the first
/// one that fails names the reason it is counted under (RejectReason):
///   1. its length is that of a header plus its type's payload plus a tag (kTruncated if
///      shorter, kOversized if longer);
///   2. the header has the magic, the version, a known type (kMalformedHeader);
///   3. the tag verifies under the key for that nonce and header (kAuthenticationFailed: a
///      forged packet, or one corrupted anywhere, header included);
///   4. it is addressed to this side's current session and, once the peer is known, comes from
///      the peer's session (kWrongSession: e.g. a packet recorded in an earlier session);
///   5. its sequence number is newer than every one accepted in this session: an already
///      accepted number is kReplayed, an older never-seen one kReordered (a late packet is
///      never applied after a newer one), one older than the 64-number window kTooOld.
/// Opening allocates nothing and throws nothing (real-time path).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/packet.hpp"

namespace hydrosteer::rt {

enum class RejectReason : std::uint8_t {
  kTruncated = 0,
  kOversized,
  kMalformedHeader,
  kAuthenticationFailed,
  kWrongSession,
  kReplayed,
  kReordered,
  kTooOld,
  kMalformedPayload,  ///< authentic, but a value no sender produces (should never happen)
  kUnexpectedType,    ///< authentic, but a type this side does not accept now
};
inline constexpr std::size_t kRejectReasonCount = 10;

[[nodiscard]] const char* to_string(RejectReason reason) noexcept;

/// What a link has sent, accepted and rejected (by reason).
struct PacketCounters {
  std::uint64_t sent = 0;
  std::uint64_t send_failed = 0;
  std::uint64_t accepted = 0;
  std::array<std::uint64_t, kRejectReasonCount> rejected{};
  [[nodiscard]] std::uint64_t rejected_total() const noexcept {
    std::uint64_t total = 0;
    for (const auto n : rejected) total += n;
    return total;
  }
  [[nodiscard]] std::uint64_t rejected_for(RejectReason r) const noexcept {
    return rejected[static_cast<std::size_t>(r)];
  }
};

/// An authenticated, decrypted packet.
struct OpenedPacket {
  PacketHeader header;
  std::array<std::uint8_t, MeasurementPayload::kWireSize> plaintext{};  ///< largest payload
  std::size_t plaintext_size = 0;
  [[nodiscard]] std::span<const std::uint8_t> payload() const noexcept {
    return {plaintext.data(), plaintext_size};
  }
};

class SecureLink {
 public:
  /// Throws std::runtime_error if libsodium cannot be initialised.
  explicit SecureLink(const PreSharedKey& key);
  ~SecureLink();
  SecureLink(const SecureLink&) = delete;
  SecureLink& operator=(const SecureLink&) = delete;

  /// A fresh random session number (never 0), from libsodium's CSPRNG.
  [[nodiscard]] static std::uint64_t random_session() noexcept;

  /// Starts a session: this side's own session number and the peer's (0: not known yet, the
  /// first authentic packet addressed to `own` sets it). Resets the sequence numbers;
  /// `peer_sequence_seen` is the peer's sequence already accepted (the hello's), so that
  /// packet is a replay from now on.
  void begin_session(std::uint64_t own_session, std::uint64_t peer_session,
                     std::uint64_t peer_sequence_seen = 0) noexcept;
  [[nodiscard]] std::uint64_t own_session() const noexcept { return own_session_; }
  [[nodiscard]] std::uint64_t peer_session() const noexcept { return peer_session_; }

  /// Seals a packet of `type` with the next sequence number into `out`; returns its length,
  /// 0 if the sequence numbers are exhausted. `receiver_session_override` replaces the peer's
  /// session in the header (a hello is addressed to session 0).
  template <class Payload>
  [[nodiscard]] std::size_t seal(PacketType type, const Payload& payload,
                                 std::span<std::uint8_t, kMaxWireSize> out) noexcept {
    std::array<std::uint8_t, Payload::kWireSize> plain{};
    encode(payload, std::span<std::uint8_t, Payload::kWireSize>(plain));
    return seal_bytes(type, plain, out);
  }

  /// Authenticates and decrypts `datagram` under the rules above. On success the receive
  /// window advances (and, if the peer was unknown, the peer's session is learnt); on failure
  /// the reason is counted and returned through `reason` (if given). A hello (receiver
  /// session 0) is accepted only by `open_hello`.
  [[nodiscard]] std::optional<OpenedPacket> open(std::span<const std::uint8_t> datagram,
                                                 RejectReason* reason = nullptr) noexcept;

  /// For the plant side: authenticates a hello (addressed to session 0). It does not change
  /// the session; the caller decides whether to begin one (with begin_session). A hello whose
  /// sender is the current peer and whose sequence is not newer counts as replayed.
  [[nodiscard]] std::optional<OpenedPacket> open_hello(std::span<const std::uint8_t> datagram,
                                                       RejectReason* reason = nullptr) noexcept;

  /// Counts a rejection found outside the link (e.g. an authentic packet of the wrong type).
  void count_rejection(RejectReason reason) noexcept {
    ++counters_.rejected[static_cast<std::size_t>(reason)];
  }
  void count_send(bool ok) noexcept { ++(ok ? counters_.sent : counters_.send_failed); }
  [[nodiscard]] const PacketCounters& counters() const noexcept { return counters_; }
  /// Sequence numbers of the current session the peer used that never arrived (or were
  /// rejected): the packets lost so far, as far as this side can tell.
  [[nodiscard]] std::uint64_t packets_missing() const noexcept {
    return highest_received_ > session_accepted_ ? highest_received_ - session_accepted_ : 0;
  }

 private:
  [[nodiscard]] std::size_t seal_bytes(PacketType type, std::span<const std::uint8_t> plain,
                                       std::span<std::uint8_t, kMaxWireSize> out) noexcept;
  [[nodiscard]] std::optional<OpenedPacket> authenticate(std::span<const std::uint8_t> datagram,
                                                         RejectReason& reason) noexcept;
  [[nodiscard]] std::optional<RejectReason> check_window(std::uint64_t sequence) const noexcept;
  void advance_window(std::uint64_t sequence) noexcept;
  std::optional<OpenedPacket> reject(RejectReason why, RejectReason* out) noexcept {
    count_rejection(why);
    if (out != nullptr) *out = why;
    return std::nullopt;
  }

  PreSharedKey key_;
  std::uint64_t own_session_ = 0;
  std::uint64_t peer_session_ = 0;
  std::uint64_t next_send_sequence_ = 1;
  std::uint64_t highest_received_ = 0;  ///< 0: nothing accepted in this session yet
  std::uint64_t received_mask_ = 0;     ///< bit i: highest_received_ - i was accepted
  std::uint64_t session_accepted_ = 0;  ///< packets accepted in this session (hello included)
  PacketCounters counters_;
};

}  // namespace hydrosteer::rt
