#pragma once
/// \file
/// Packet-side fault injection on one side of the HIL link: what that side's sender does to
/// its own outgoing datagrams, keyed by the tick a datagram belongs to. The receiver's rules
/// (secure_link.hpp) and the supervisor must then cope:
///   - a burst of packet loss: every datagram of ticks [loss_start_tick, + loss_ticks) is dropped;
///   - random loss: each tick's datagrams dropped with probability loss_probability, decided by
///     a hash of (loss_seed, tick), so a run's losses are the same every time;
///   - a corrupted packet: the datagram of corrupt_tick has one ciphertext byte flipped (the
///     receiver rejects it as authentication_failed);
///   - a replayed packet: at replay_tick the datagram of the previous tick is sent again, byte
///     for byte, after the current one (rejected as replayed);
///   - a delay spike: datagrams from delay_tick on are held back for delay_s and then delivered
///     in their order (the receiver sees silence, then a burst; stale ones are rejected or
///     superseded).
/// The same four faults can also be switched at run time (a [faults] window of the loop:
/// set_drop / corrupt_next / replay_next / set_hold), whatever the tick.
/// Everything is preallocated; `send` is noexcept and allocates nothing (the real-time path).

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "hydrosteer/rt/clock.hpp"
#include "hydrosteer/rt/packet.hpp"

namespace hydrosteer::rt {

struct LinkFaultSpec {
  std::int64_t loss_start_tick = -1;  ///< -1: no loss burst
  std::int64_t loss_ticks = 0;        ///< length of the burst, in ticks
  std::int64_t corrupt_tick = -1;     ///< -1: none
  std::int64_t replay_tick = -1;      ///< -1: none (must be >= 1: it replays tick - 1)
  std::int64_t delay_tick = -1;       ///< -1: no delay spike
  double delay_s = 0.0;               ///< length of the spike, s (bounded by kMaxDelayed packets)
  double loss_probability = 0.0;      ///< random loss per tick, [0, 1)
  std::uint64_t loss_seed = 1;        ///< the random loss's seed
  [[nodiscard]] bool any() const noexcept {
    return loss_start_tick >= 0 || corrupt_tick >= 0 || replay_tick >= 0 || delay_tick >= 0 ||
           loss_probability > 0.0;
  }
  /// Whether random loss drops the datagrams of `tick` (splitmix64 of seed and tick).
  [[nodiscard]] bool randomly_lost(std::int64_t tick) const noexcept {
    if (!(loss_probability > 0.0) || tick < 1) return false;  // tick 0 answers the handshake
    std::uint64_t z = loss_seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(tick) + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53 < loss_probability;
  }
};

/// Throws std::invalid_argument for inconsistent values (negative lengths, a replay of tick -1,
/// a delay longer than the holding queue covers at `control_period_s`). Keys are named as in
/// the [faults] table.
void validate(const LinkFaultSpec& spec, double control_period_s);

/// What the injector did (for rt_stats.json and the tests).
struct LinkFaultCounters {
  std::uint64_t dropped = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t replayed = 0;
  std::uint64_t delayed = 0;
};

/// A sender's outgoing path with the faults applied. `Transmit` is any callable
/// `bool(std::span<const std::uint8_t>) noexcept` that puts one datagram on the wire.
class FaultyTransmitter {
 public:
  static constexpr std::size_t kMaxDelayed = 1024;  ///< datagrams a delay spike can hold

  explicit FaultyTransmitter(const LinkFaultSpec& spec = {}) noexcept : spec_(spec) {}

  /// Sends the datagram of `tick` (now_ns: CLOCK_MONOTONIC) through the faults. Returns false
  /// only if `transmit` failed; dropped or held datagrams count as sent.
  template <class Transmit>
  bool send(std::int64_t tick, std::span<const std::uint8_t> datagram, std::int64_t now_ns,
            Transmit&& transmit) noexcept {
    bool ok = flush(now_ns, transmit);
    const bool in_loss = drop_ || spec_.randomly_lost(tick) ||
                         (spec_.loss_start_tick >= 0 && tick >= spec_.loss_start_tick &&
                          tick < spec_.loss_start_tick + spec_.loss_ticks);
    std::array<std::uint8_t, kMaxWireSize> bytes{};
    const std::size_t size = datagram.size() < bytes.size() ? datagram.size() : bytes.size();
    for (std::size_t i = 0; i < size; ++i) bytes[i] = datagram[i];
    const std::span<const std::uint8_t> out(bytes.data(), size);
    if (in_loss) {
      ++counters_.dropped;
    } else {
      if ((tick == spec_.corrupt_tick || corrupt_next_) && size > PacketHeader::kWireSize) {
        bytes[PacketHeader::kWireSize] ^= 0x01u;  // first ciphertext byte
        ++counters_.corrupted;
        corrupt_next_ = false;
      }
      if (spec_.delay_tick >= 0 && tick == spec_.delay_tick && held_count_ == 0) {
        release_at_ns_ = now_ns + seconds_to_ns(spec_.delay_s);
        delaying_ = true;
      }
      if (hold_ && !delaying_) {
        release_at_ns_ = std::numeric_limits<std::int64_t>::max();  // until set_hold(false)
        delaying_ = true;
      }
      if (delaying_) {
        hold(out);
      } else {
        ok = transmit(out) && ok;
      }
      if ((tick == spec_.replay_tick || replay_next_) && previous_size_ > 0) {
        replay_next_ = false;
        const std::span<const std::uint8_t> old(previous_.data(), previous_size_);
        ok = (delaying_ ? (hold(old), true) : transmit(old)) && ok;
        ++counters_.replayed;
      }
    }
    for (std::size_t i = 0; i < size; ++i) previous_[i] = datagram[i];
    previous_size_ = size;
    return ok;
  }

  /// Delivers held datagrams whose delay is over (call it regularly, e.g. every tick).
  template <class Transmit>
  bool flush(std::int64_t now_ns, Transmit&& transmit) noexcept {
    if (!delaying_ || now_ns < release_at_ns_) return true;
    bool ok = true;
    for (std::size_t i = 0; i < held_count_; ++i) {
      ok = transmit(std::span<const std::uint8_t>(held_[i].bytes.data(), held_[i].size)) && ok;
    }
    held_count_ = 0;
    delaying_ = false;
    return ok;
  }

  // --- run-time switches (a fault window of the loop) ---
  /// Drop every datagram while on.
  void set_drop(bool on) noexcept { drop_ = on; }
  /// Flip a ciphertext bit of the next datagram.
  void corrupt_next() noexcept { corrupt_next_ = true; }
  /// Send the previous datagram again after the next one.
  void replay_next() noexcept { replay_next_ = true; }
  /// Hold datagrams back while on; switching it off delivers them, in order, at the next send
  /// or flush.
  void set_hold(bool on) noexcept {
    hold_ = on;
    if (!on && delaying_ && release_at_ns_ == std::numeric_limits<std::int64_t>::max()) {
      release_at_ns_ = std::numeric_limits<std::int64_t>::min();
    }
  }

  [[nodiscard]] const LinkFaultCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const LinkFaultSpec& spec() const noexcept { return spec_; }

 private:
  struct Held {
    std::array<std::uint8_t, kMaxWireSize> bytes{};
    std::size_t size = 0;
  };
  void hold(std::span<const std::uint8_t> datagram) noexcept {
    if (held_count_ == held_.size()) {
      ++counters_.dropped;  // validate() sizes the spike so this does not happen
      return;
    }
    Held& slot = held_[held_count_++];
    for (std::size_t i = 0; i < datagram.size(); ++i) slot.bytes[i] = datagram[i];
    slot.size = datagram.size();
    ++counters_.delayed;
  }

  LinkFaultSpec spec_;
  LinkFaultCounters counters_;
  std::array<std::uint8_t, kMaxWireSize> previous_{};
  std::size_t previous_size_ = 0;
  std::array<Held, kMaxDelayed> held_{};
  std::size_t held_count_ = 0;
  bool delaying_ = false;
  std::int64_t release_at_ns_ = 0;
  bool drop_ = false;
  bool corrupt_next_ = false;
  bool replay_next_ = false;
  bool hold_ = false;
};

}  // namespace hydrosteer::rt
