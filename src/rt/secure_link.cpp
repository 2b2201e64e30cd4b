#include "hydrosteer/rt/secure_link.hpp"

#include <stdexcept>
#include <string_view>

#include <sodium.h>

namespace hydrosteer::rt {

namespace {
constexpr std::size_t kNonceSize = crypto_aead_xchacha20poly1305_ietf_NPUBBYTES;
constexpr std::uint64_t kWindowBits = 64;
/// Domain separation of the session-key derivation (the file comment of secure_link.hpp).
constexpr std::string_view kSessionKeyLabel = "hydrosteer-hil-session-v2";
static_assert(kNonceSize == 3 * sizeof(std::uint64_t), "nonce = sender || receiver || sequence");
static_assert(crypto_aead_xchacha20poly1305_ietf_KEYBYTES == sizeof(PreSharedKey::bytes));
static_assert(crypto_aead_xchacha20poly1305_ietf_KEYBYTES == sizeof(SessionKey::bytes));
static_assert(crypto_aead_xchacha20poly1305_ietf_ABYTES == kAuthTagSize);
static_assert(crypto_generichash_BYTES == sizeof(SessionKey::bytes));
static_assert(sizeof(PreSharedKey::bytes) >= crypto_generichash_KEYBYTES_MIN);

void put_le64(std::uint8_t* out, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::array<std::uint8_t, kNonceSize> nonce_of(const PacketHeader& h) noexcept {
  std::array<std::uint8_t, kNonceSize> nonce{};
  put_le64(nonce.data(), h.sender_session);
  put_le64(nonce.data() + 8, h.receiver_session);
  put_le64(nonce.data() + 16, h.sequence);
  return nonce;
}
}  // namespace

const char* to_string(RejectReason reason) noexcept {
  switch (reason) {
    case RejectReason::kTruncated: return "truncated";
    case RejectReason::kOversized: return "oversized";
    case RejectReason::kMalformedHeader: return "malformed_header";
    case RejectReason::kAuthenticationFailed: return "authentication_failed";
    case RejectReason::kWrongSession: return "wrong_session";
    case RejectReason::kReplayed: return "replayed";
    case RejectReason::kReordered: return "reordered";
    case RejectReason::kTooOld: return "too_old";
    case RejectReason::kMalformedPayload: return "malformed_payload";
    case RejectReason::kUnexpectedType: return "unexpected_type";
    case RejectReason::kHelloRefused: return "hello_refused";
    case RejectReason::kStaleHandshake: return "stale_handshake";
  }
  return "unknown";
}

SecureLink::SecureLink(const PreSharedKey& key) : psk_(key) {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
}

SecureLink::~SecureLink() {
  sodium_memzero(psk_.bytes.data(), psk_.bytes.size());
  sodium_memzero(session_key_.bytes.data(), session_key_.bytes.size());
}

std::uint64_t SecureLink::random_session() noexcept {
  std::uint64_t session = 0;
  while (session == 0) randombytes_buf(&session, sizeof session);
  return session;
}

HandshakeNonce SecureLink::random_nonce() noexcept {
  HandshakeNonce nonce{};
  randombytes_buf(nonce.data(), nonce.size());
  return nonce;
}

SessionKey SecureLink::derive_session_key(std::uint64_t controller_session,
                                          std::uint64_t plant_session,
                                          const HandshakeNonce& controller_nonce,
                                          const HandshakeNonce& plant_nonce) const noexcept {
  std::array<std::uint8_t, kSessionKeyLabel.size() + 16 + 32> input{};
  std::size_t at = 0;
  for (const char c : kSessionKeyLabel) input[at++] = static_cast<std::uint8_t>(c);
  put_le64(input.data() + at, controller_session);
  put_le64(input.data() + at + 8, plant_session);
  at += 16;
  for (const std::uint8_t b : controller_nonce) input[at++] = b;
  for (const std::uint8_t b : plant_nonce) input[at++] = b;
  SessionKey key;
  crypto_generichash(key.bytes.data(), key.bytes.size(), input.data(), input.size(),
                     psk_.bytes.data(), psk_.bytes.size());
  return key;
}

void SecureLink::begin_session(std::uint64_t own_session, std::uint64_t peer_session,
                               const SessionKey& key, std::uint64_t peer_sequence_seen) noexcept {
  own_session_ = own_session;
  peer_session_ = peer_session;
  session_key_ = key;
  has_session_key_ = true;
  next_send_sequence_ = 1;
  highest_received_ = peer_sequence_seen;
  received_mask_ = peer_sequence_seen == 0 ? 0 : 1;
  session_accepted_ = 0;
}

void SecureLink::end_session() noexcept {
  sodium_memzero(session_key_.bytes.data(), session_key_.bytes.size());
  has_session_key_ = false;
  own_session_ = 0;
  peer_session_ = 0;
  highest_received_ = 0;
  received_mask_ = 0;
  session_accepted_ = 0;
}

std::size_t SecureLink::seal_bytes(PacketType type, std::uint64_t sender, std::uint64_t receiver,
                                   std::uint64_t& sequence,
                                   const std::array<std::uint8_t, 32>& key,
                                   std::span<const std::uint8_t> plain,
                                   std::span<std::uint8_t, kMaxWireSize> out) noexcept {
  if (sequence == 0) return 0;  // wrapped: never reuse a nonce
  PacketHeader header;
  header.type = type;
  header.sender_session = sender;
  header.receiver_session = receiver;
  header.sequence = sequence++;
  encode(header, out.first<PacketHeader::kWireSize>());
  const auto nonce = nonce_of(header);
  unsigned long long cipher_size = 0;
  crypto_aead_xchacha20poly1305_ietf_encrypt(
      out.data() + PacketHeader::kWireSize, &cipher_size, plain.data(), plain.size(), out.data(),
      PacketHeader::kWireSize, nullptr, nonce.data(), key.data());
  return PacketHeader::kWireSize + static_cast<std::size_t>(cipher_size);
}

std::optional<OpenedPacket> SecureLink::authenticate(std::span<const std::uint8_t> datagram,
                                                     bool handshake,
                                                     RejectReason& reason) noexcept {
  // The header is parsed before authentication only to know the expected length and key; a
  // forged type or session fails the tag check below.
  if (datagram.size() < PacketHeader::kWireSize) {
    reason = RejectReason::kTruncated;
    return std::nullopt;
  }
  const auto header = decode_header(datagram);
  if (!header) {
    reason = RejectReason::kMalformedHeader;
    return std::nullopt;
  }
  const std::size_t expected = PacketHeader::kWireSize + payload_size(header->type) + kAuthTagSize;
  if (datagram.size() < expected) {
    reason = RejectReason::kTruncated;
    return std::nullopt;
  }
  if (datagram.size() > expected) {
    reason = RejectReason::kOversized;
    return std::nullopt;
  }
  if (is_handshake(header->type) != handshake) {
    reason = RejectReason::kUnexpectedType;
    return std::nullopt;
  }
  if (!handshake && !has_session_key_) {
    reason = RejectReason::kWrongSession;  // no session: no key to open it with
    return std::nullopt;
  }
  OpenedPacket opened;
  opened.header = *header;
  const auto nonce = nonce_of(*header);
  const std::uint8_t* key = handshake ? psk_.bytes.data() : session_key_.bytes.data();
  unsigned long long plain_size = 0;
  if (crypto_aead_xchacha20poly1305_ietf_decrypt(
          opened.plaintext.data(), &plain_size, nullptr, datagram.data() + PacketHeader::kWireSize,
          datagram.size() - PacketHeader::kWireSize, datagram.data(), PacketHeader::kWireSize,
          nonce.data(), key) != 0) {
    reason = RejectReason::kAuthenticationFailed;
    return std::nullopt;
  }
  opened.plaintext_size = static_cast<std::size_t>(plain_size);
  return opened;
}

std::optional<RejectReason> SecureLink::check_window(std::uint64_t sequence) const noexcept {
  if (sequence == 0) return RejectReason::kMalformedHeader;  // senders start at 1
  if (sequence > highest_received_) return std::nullopt;
  const std::uint64_t age = highest_received_ - sequence;
  if (age >= kWindowBits) return RejectReason::kTooOld;
  return (received_mask_ >> age) & 1u ? RejectReason::kReplayed : RejectReason::kReordered;
}

void SecureLink::advance_window(std::uint64_t sequence) noexcept {
  const std::uint64_t shift = sequence - highest_received_;
  received_mask_ = shift >= kWindowBits ? 0 : received_mask_ << shift;
  received_mask_ |= 1u;
  highest_received_ = sequence;
}

std::optional<OpenedPacket> SecureLink::open(std::span<const std::uint8_t> datagram,
                                             RejectReason* reason) noexcept {
  RejectReason why{};
  auto opened = authenticate(datagram, false, why);
  if (!opened) return reject(why, reason);
  const PacketHeader& h = opened->header;
  if (own_session_ == 0 || h.receiver_session != own_session_ ||
      h.sender_session != peer_session_ || h.sender_session == 0) {
    return reject(RejectReason::kWrongSession, reason);
  }
  if (const auto late = check_window(h.sequence)) return reject(*late, reason);
  advance_window(h.sequence);
  ++counters_.accepted;
  ++session_accepted_;
  return opened;
}

std::optional<OpenedPacket> SecureLink::open_handshake(std::span<const std::uint8_t> datagram,
                                                       RejectReason* reason) noexcept {
  RejectReason why{};
  auto opened = authenticate(datagram, true, why);
  if (!opened) return reject(why, reason);
  const PacketHeader& h = opened->header;
  const bool hello = h.type == PacketType::kHello;
  if (h.sender_session == 0 || (hello != (h.receiver_session == 0))) {
    return reject(RejectReason::kWrongSession, reason);
  }
  return opened;
}

}  // namespace hydrosteer::rt
