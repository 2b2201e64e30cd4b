// The authenticated link: one test per attack (forged, corrupted, truncated, replayed,
// reordered, from another session), each rejected, counted under its reason and never applied;
// nonces never repeat; opening allocates nothing.
#include "hydrosteer/rt/secure_link.hpp"

#include <set>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

using Datagram = std::vector<std::uint8_t>;

/// A controller-side and a plant-side link in an established session.
struct LinkPair {
  PreSharedKey key = generate_key();
  SecureLink controller{key};
  SecureLink plant{key};
  LinkPair() {
    const SessionKey k = controller.derive_session_key(11, 22, {}, {});
    controller.begin_session(11, 22, k);
    plant.begin_session(22, 11, k);
  }
};

Datagram command(SecureLink& link, std::int64_t tick, double voltage_V) {
  CommandPayload c;
  c.tick = tick;
  c.voltage_V = voltage_V;
  std::array<std::uint8_t, kMaxWireSize> out{};
  const std::size_t size = link.seal(PacketType::kCommand, c, out);
  return Datagram(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(size));
}

/// Opens a datagram; the applied voltage, or nullopt with the reason.
std::optional<double> receive(SecureLink& link, const Datagram& d, RejectReason* why = nullptr) {
  const auto opened = link.open(d, why);
  if (!opened) return std::nullopt;
  return decode_command(opened->payload())->voltage_V;
}

TEST(SecureLink, AnAuthenticPacketOpensToWhatWasSealed) {
  LinkPair p;
  const Datagram d = command(p.controller, 7, 1.5);
  EXPECT_EQ(d.size(), kWireSizeOf<CommandPayload>);
  EXPECT_EQ(receive(p.plant, d), 1.5);
  EXPECT_EQ(p.plant.counters().accepted, 1u);
  EXPECT_EQ(p.plant.counters().rejected_total(), 0u);
}

TEST(SecureLink, AttackForgedPacketUnderAnotherKeyIsRejected) {
  LinkPair p;
  SecureLink attacker(generate_key());
  // Even with the right sessions and sequence, and a key derived as the session's is.
  attacker.begin_session(11, 22, attacker.derive_session_key(11, 22, {}, {}));
  RejectReason why{};
  EXPECT_FALSE(receive(p.plant, command(attacker, 0, 10.0), &why));
  EXPECT_EQ(why, RejectReason::kAuthenticationFailed);
  EXPECT_EQ(p.plant.counters().rejected_for(RejectReason::kAuthenticationFailed), 1u);
  EXPECT_EQ(p.plant.counters().accepted, 0u);
  // The genuine packet with that sequence number is still accepted afterwards.
  EXPECT_EQ(receive(p.plant, command(p.controller, 0, 1.0)), 1.0);
}

TEST(SecureLink, AttackCorruptedPacketAnyBitAnywhereIsRejected) {
  LinkPair p;
  const Datagram good = command(p.controller, 3, 2.0);
  std::size_t rejected = 0;
  for (std::size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      Datagram bad = good;
      bad[byte] ^= static_cast<std::uint8_t>(1u << bit);
      RejectReason why{};
      EXPECT_FALSE(receive(p.plant, bad, &why)) << "byte " << byte << " bit " << bit;
      // Header bits the decoder checks are malformed; a changed type changes the expected
      // length (truncated / oversized); every other bit fails the tag.
      EXPECT_TRUE(why == RejectReason::kAuthenticationFailed ||
                  why == RejectReason::kMalformedHeader || why == RejectReason::kTruncated ||
                  why == RejectReason::kOversized)
          << to_string(why);
      ++rejected;
    }
  }
  EXPECT_EQ(p.plant.counters().rejected_total(), rejected);
  EXPECT_GE(p.plant.counters().rejected_for(RejectReason::kAuthenticationFailed),
            8u * (good.size() - 8));  // all payload, tag, session and sequence bits
  EXPECT_EQ(p.plant.counters().accepted, 0u);
  EXPECT_EQ(receive(p.plant, good), 2.0);  // the intact packet still opens
}

TEST(SecureLink, AttackTruncatedOrExtendedPacketIsRejectedByLength) {
  LinkPair p;
  const Datagram good = command(p.controller, 3, 2.0);
  for (std::size_t size = 0; size < good.size(); ++size) {
    RejectReason why{};
    EXPECT_FALSE(receive(p.plant, Datagram(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(size)), &why));
    EXPECT_EQ(why, RejectReason::kTruncated) << size;
  }
  Datagram longer = good;
  longer.push_back(0);
  RejectReason why{};
  EXPECT_FALSE(receive(p.plant, longer, &why));
  EXPECT_EQ(why, RejectReason::kOversized);
  EXPECT_EQ(p.plant.counters().rejected_for(RejectReason::kTruncated), good.size());
  EXPECT_EQ(receive(p.plant, good), 2.0);
}

TEST(SecureLink, AttackReplayedPacketIsRejectedEveryTime) {
  LinkPair p;
  const Datagram first = command(p.controller, 1, 1.0);
  const Datagram second = command(p.controller, 2, 2.0);
  EXPECT_EQ(receive(p.plant, first), 1.0);
  EXPECT_EQ(receive(p.plant, second), 2.0);
  for (int i = 0; i < 3; ++i) {
    RejectReason why{};
    EXPECT_FALSE(receive(p.plant, first, &why));
    EXPECT_EQ(why, RejectReason::kReplayed);
    EXPECT_FALSE(receive(p.plant, second, &why));
    EXPECT_EQ(why, RejectReason::kReplayed);
  }
  EXPECT_EQ(p.plant.counters().rejected_for(RejectReason::kReplayed), 6u);
  EXPECT_EQ(p.plant.counters().accepted, 2u);
}

TEST(SecureLink, AttackReorderedPacketArrivingAfterANewerOneIsRejected) {
  LinkPair p;
  const Datagram one = command(p.controller, 1, 1.0);
  const Datagram two = command(p.controller, 2, 2.0);
  const Datagram three = command(p.controller, 3, 3.0);
  EXPECT_EQ(receive(p.plant, one), 1.0);
  EXPECT_EQ(receive(p.plant, three), 3.0);  // two is lost or late
  RejectReason why{};
  EXPECT_FALSE(receive(p.plant, two, &why));  // never applied after a newer command
  EXPECT_EQ(why, RejectReason::kReordered);
  EXPECT_FALSE(receive(p.plant, two, &why));
  EXPECT_EQ(why, RejectReason::kReordered);  // still not seen, still older than three
  // Far older than the window: too old to tell.
  std::vector<Datagram> many;
  for (int i = 0; i < 70; ++i) many.push_back(command(p.controller, 4 + i, 0.0));
  EXPECT_TRUE(receive(p.plant, many.back()));
  EXPECT_FALSE(receive(p.plant, many.front(), &why));
  EXPECT_EQ(why, RejectReason::kTooOld);
  EXPECT_EQ(p.plant.counters().rejected_for(RejectReason::kReordered), 2u);
  EXPECT_EQ(p.plant.counters().rejected_for(RejectReason::kTooOld), 1u);
}

TEST(SecureLink, AttackPacketFromAnEarlierSessionIsRejected) {
  LinkPair p;
  const Datagram recorded = command(p.controller, 1, 5.0);
  EXPECT_EQ(receive(p.plant, recorded), 5.0);
  // A new session (fresh numbers and nonces on both sides, so a new key): the recording no
  // longer even authenticates, although its tag was genuine in its own session.
  HandshakeNonce n{};
  n[0] = 1;
  const SessionKey next = p.controller.derive_session_key(33, 44, n, n);
  p.controller.begin_session(33, 44, next);
  p.plant.begin_session(44, 33, next);
  RejectReason why{};
  EXPECT_FALSE(receive(p.plant, recorded, &why));
  EXPECT_EQ(why, RejectReason::kAuthenticationFailed);
  // Even in a new session under the old key, its session numbers are not the session's.
  p.plant.begin_session(44, 33, p.controller.derive_session_key(11, 22, {}, {}));
  EXPECT_FALSE(receive(p.plant, recorded, &why));
  EXPECT_EQ(why, RejectReason::kWrongSession);
  p.plant.begin_session(44, 33, next);
  EXPECT_EQ(receive(p.plant, command(p.controller, 1, 6.0)), 6.0);
}

TEST(SecureLink, HandshakePacketsAreSealedUnderTheKeyAndOpenedOnlyAsHandshakes) {
  const PreSharedKey key = generate_key();
  SecureLink controller(key);
  SecureLink plant(key);
  SecureLink stranger(generate_key());
  std::array<std::uint8_t, kMaxWireSize> out{};
  const std::size_t size = controller.seal_handshake(PacketType::kHello, HelloPayload{}, 5, 0, out);
  ASSERT_EQ(size, kWireSizeOf<HelloPayload>);
  const Datagram hello(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(size));
  RejectReason why{};
  EXPECT_FALSE(plant.open(hello, &why));  // not a session packet
  EXPECT_EQ(why, RejectReason::kUnexpectedType);
  EXPECT_TRUE(plant.open_handshake(hello));
  EXPECT_FALSE(stranger.open_handshake(hello, &why));
  EXPECT_EQ(why, RejectReason::kAuthenticationFailed);
  // No session data is sealed or opened before a session key exists.
  EXPECT_EQ(controller.seal(PacketType::kCommand, CommandPayload{}, out), 0u);
  // A data type is never sealed as a handshake.
  EXPECT_EQ(controller.seal_handshake(PacketType::kCommand, CommandPayload{}, 5, 6, out), 0u);
  // Session keys depend on every input of the handshake.
  HandshakeNonce a{};
  HandshakeNonce b{};
  b[15] = 1;
  const auto k = [&](std::uint64_t c, std::uint64_t p, const HandshakeNonce& x,
                     const HandshakeNonce& y) { return controller.derive_session_key(c, p, x, y).bytes; };
  EXPECT_NE(k(1, 2, a, a), k(1, 3, a, a));
  EXPECT_NE(k(1, 2, a, a), k(4, 2, a, a));
  EXPECT_NE(k(1, 2, a, a), k(1, 2, b, a));
  EXPECT_NE(k(1, 2, a, a), k(1, 2, a, b));
  EXPECT_NE(k(1, 2, a, a), stranger.derive_session_key(1, 2, a, a).bytes);
  EXPECT_NE(SecureLink::random_nonce(), SecureLink::random_nonce());
}

TEST(SecureLink, NoncesNeverRepeatAcrossDirectionsPacketsAndSessions) {
  LinkPair p;
  std::set<std::tuple<std::uint64_t, std::uint64_t, std::uint64_t>> nonces;
  const auto record = [&](const Datagram& d) {
    const auto h = decode_header(d);
    ASSERT_TRUE(h);
    EXPECT_TRUE(nonces.emplace(h->sender_session, h->receiver_session, h->sequence).second);
  };
  for (int i = 0; i < 100; ++i) {
    record(command(p.controller, i, 0.0));  // controller -> plant
    record(command(p.plant, i, 0.0));       // plant -> controller (same payload, other nonce)
  }
  p.controller.begin_session(SecureLink::random_session(), 22,
                             p.controller.derive_session_key(1, 22, {}, {}));
  for (int i = 0; i < 100; ++i) record(command(p.controller, i, 0.0));
  EXPECT_EQ(nonces.size(), 300u);
  // Same plaintext, different nonce: different ciphertext.
  const Datagram a = command(p.controller, 1, 1.0);
  const Datagram b = command(p.controller, 1, 1.0);
  EXPECT_FALSE(std::equal(a.begin() + PacketHeader::kWireSize, a.end(),
                          b.begin() + PacketHeader::kWireSize));
  EXPECT_NE(SecureLink::random_session(), SecureLink::random_session());
}

TEST(SecureLink, SealAndOpenAllocateNothing) {
  LinkPair p;
  std::array<std::uint8_t, kMaxWireSize> out{};
  CommandPayload c;
  std::size_t opened = 0;
  {
    hydrosteer::testing::AllocationScope scope;
    for (int i = 0; i < 100; ++i) {
      c.tick = i;
      const std::size_t size = p.controller.seal(PacketType::kCommand, c, out);
      if (p.plant.open(std::span<const std::uint8_t>(out.data(), size))) ++opened;
      (void)p.plant.open(std::span<const std::uint8_t>(out.data(), size));  // a replay
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_EQ(opened, 100u);
}

}  // namespace
}  // namespace hydrosteer::rt
