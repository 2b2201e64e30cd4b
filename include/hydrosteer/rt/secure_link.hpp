#pragma once
/// \file
/// The HIL link's authenticated encryption, its handshake and its acceptance rules.
///
/// Cipher: libsodium's XChaCha20-Poly1305 (IETF) AEAD. The 32-byte header is the associated
/// data (authenticated, in clear); the payload is encrypted; the 16-byte tag follows.
///
/// Keys. The pre-shared key (PSK, key_file.hpp) seals only the three handshake packets (hello,
/// challenge, confirm). Every session's data (measurements, commands, goodbye) is sealed under
/// a session key derived from the PSK and both sides' fresh nonces,
///     K_s = BLAKE2b-256(key = PSK, "hydrosteer-hil-session-v2" || controller session ||
///                       plant session || controller nonce || plant nonce),
/// so a packet recorded in one session does not even authenticate in another.
///
/// Handshake (a challenge-response in the style of an authenticated key exchange: each side
/// proves it holds the PSK *now*, with a nonce the other side just drew):
///   1. controller -> plant  hello {mode, T_c, K, N_c}            (PSK; sender c, receiver 0)
///   2. plant -> controller  challenge {N_c, N_p}                   (PSK; sender p, receiver c)
///      p and N_p are fresh for this hello; the plant keeps (c, p, N_c, N_p) as a pending
///      challenge (at most kPendingChallenges, each for kChallengeLifetime, used once).
///   3. controller -> plant  confirm {N_c, N_p}                     (PSK; sender c, receiver p)
///   4. the plant accepts a confirm only for a pending, unexpired, unused challenge with the
///      same c, p, N_c and N_p; it then starts the session (c, p, K_s) and answers with the
///      measurement of instant 0 (under K_s).
/// No captured packet can open a session: a replayed hello only draws a new challenge (with a
/// new N_p the replayer cannot confirm without the PSK); a replayed confirm names a challenge
/// that was used or has expired; a replayed data packet fails under the new session key.
///
/// Nonces (24 bytes) = sender_session (8, LE) || receiver_session (8, LE) || sequence (8, LE),
/// all three taken from the header. Under one key no nonce repeats: handshake packets count one
/// sequence per link that never resets; session packets count 1, 2, 3, ... per sender under
/// that session's own key, and a link refuses to send past 2^64 - 1.
///
/// A received session datagram is applied only if every rule holds, checked in this order;
/// the first one that fails names the reason it is counted under (RejectReason):
///   1. its length is that of a header plus its type's payload plus a tag (kTruncated if
///      shorter, kOversized if longer);
///   2. the header has the magic, the version, a known type (kMalformedHeader);
///   3. the tag verifies under the key for that nonce and header (kAuthenticationFailed: a
///      forged packet, or one corrupted anywhere, header included, or one of another session);
///   4. it is addressed to this side's current session and comes from the peer's session
///      (kWrongSession);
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
  kHelloRefused,      ///< an authentic hello the plant does not serve (period, busy)
  kStaleHandshake,    ///< a challenge or confirm for no pending exchange (a replay, or late)
};
inline constexpr std::size_t kRejectReasonCount = 12;

/// A session's data key (32 bytes, XChaCha20-Poly1305).
struct SessionKey {
  std::array<std::uint8_t, 32> bytes{};
};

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
  /// A fresh random handshake nonce, from libsodium's CSPRNG.
  [[nodiscard]] static HandshakeNonce random_nonce() noexcept;
  /// K_s of the handshake (the file comment).
  [[nodiscard]] SessionKey derive_session_key(std::uint64_t controller_session,
                                              std::uint64_t plant_session,
                                              const HandshakeNonce& controller_nonce,
                                              const HandshakeNonce& plant_nonce) const noexcept;

  /// Starts a session under `key`: this side's session number and the peer's; resets the
  /// session's sequence numbers (`peer_sequence_seen`: the peer's number already accepted).
  void begin_session(std::uint64_t own_session, std::uint64_t peer_session, const SessionKey& key,
                     std::uint64_t peer_sequence_seen = 0) noexcept;
  /// Forgets the session: nothing is accepted or sealed as session data until the next one.
  void end_session() noexcept;
  [[nodiscard]] bool in_session() const noexcept { return has_session_key_; }
  [[nodiscard]] std::uint64_t own_session() const noexcept { return own_session_; }
  [[nodiscard]] std::uint64_t peer_session() const noexcept { return peer_session_; }

  /// Seals a session packet (measurement, command, goodbye) under the session key with the next
  /// sequence number into `out`; returns its length, 0 without a session or once the sequence
  /// numbers are exhausted.
  template <class Payload>
  [[nodiscard]] std::size_t seal(PacketType type, const Payload& payload,
                                 std::span<std::uint8_t, kMaxWireSize> out) noexcept {
    if (!has_session_key_ || is_handshake(type)) return 0;
    std::array<std::uint8_t, Payload::kWireSize> plain{};
    encode(payload, std::span<std::uint8_t, Payload::kWireSize>(plain));
    return seal_bytes(type, own_session_, peer_session_, next_send_sequence_, session_key_.bytes,
                      plain, out);
  }
  /// Seals a handshake packet (hello, challenge, confirm) under the PSK, from `sender` to
  /// `receiver` (0 for a hello), with the link's handshake sequence; 0 for another type.
  template <class Payload>
  [[nodiscard]] std::size_t seal_handshake(PacketType type, const Payload& payload,
                                           std::uint64_t sender, std::uint64_t receiver,
                                           std::span<std::uint8_t, kMaxWireSize> out) noexcept {
    if (!is_handshake(type)) return 0;
    std::array<std::uint8_t, Payload::kWireSize> plain{};
    encode(payload, std::span<std::uint8_t, Payload::kWireSize>(plain));
    return seal_bytes(type, sender, receiver, next_handshake_sequence_, psk_.bytes, plain, out);
  }

  /// Authenticates and decrypts a session datagram under the rules above. On success the
  /// receive window advances; on failure the reason is counted and returned through `reason`.
  [[nodiscard]] std::optional<OpenedPacket> open(std::span<const std::uint8_t> datagram,
                                                 RejectReason* reason = nullptr) noexcept;

  /// Authenticates a handshake datagram under the PSK (a hello addressed to session 0, a
  /// challenge or confirm addressed to a nonzero session; never from session 0). It changes no
  /// state and counts nothing on success: freshness is the caller's to check (the nonces), and
  /// so is counting it accepted (count_accepted) or refused (count_rejection).
  [[nodiscard]] std::optional<OpenedPacket> open_handshake(std::span<const std::uint8_t> datagram,
                                                           RejectReason* reason = nullptr) noexcept;

  /// Counts a rejection found outside the link (e.g. an authentic packet of the wrong type).
  void count_rejection(RejectReason reason) noexcept {
    ++counters_.rejected[static_cast<std::size_t>(reason)];
  }
  void count_accepted() noexcept { ++counters_.accepted; }
  void count_send(bool ok) noexcept { ++(ok ? counters_.sent : counters_.send_failed); }
  [[nodiscard]] const PacketCounters& counters() const noexcept { return counters_; }
  /// Sequence numbers of the current session the peer used that never arrived (or were
  /// rejected): the packets lost so far, as far as this side can tell.
  [[nodiscard]] std::uint64_t packets_missing() const noexcept {
    return highest_received_ > session_accepted_ ? highest_received_ - session_accepted_ : 0;
  }

  [[nodiscard]] static constexpr bool is_handshake(PacketType type) noexcept {
    return type == PacketType::kHello || type == PacketType::kChallenge ||
           type == PacketType::kConfirm;
  }

 private:
  [[nodiscard]] std::size_t seal_bytes(PacketType type, std::uint64_t sender,
                                       std::uint64_t receiver, std::uint64_t& sequence,
                                       const std::array<std::uint8_t, 32>& key,
                                       std::span<const std::uint8_t> plain,
                                       std::span<std::uint8_t, kMaxWireSize> out) noexcept;
  [[nodiscard]] std::optional<OpenedPacket> authenticate(std::span<const std::uint8_t> datagram,
                                                         bool handshake,
                                                         RejectReason& reason) noexcept;
  [[nodiscard]] std::optional<RejectReason> check_window(std::uint64_t sequence) const noexcept;
  void advance_window(std::uint64_t sequence) noexcept;
  std::optional<OpenedPacket> reject(RejectReason why, RejectReason* out) noexcept {
    count_rejection(why);
    if (out != nullptr) *out = why;
    return std::nullopt;
  }

  PreSharedKey psk_;
  SessionKey session_key_;
  bool has_session_key_ = false;
  std::uint64_t own_session_ = 0;
  std::uint64_t peer_session_ = 0;
  std::uint64_t next_send_sequence_ = 1;
  std::uint64_t next_handshake_sequence_ = 1;  ///< never reset (PSK nonces never repeat)
  std::uint64_t highest_received_ = 0;  ///< 0: nothing accepted in this session yet
  std::uint64_t received_mask_ = 0;     ///< bit i: highest_received_ - i was accepted
  std::uint64_t session_accepted_ = 0;  ///< packets accepted in this session
  PacketCounters counters_;
};

}  // namespace hydrosteer::rt
