#pragma once
/// \file
/// Lock-free single-producer / single-consumer mailbox for replacing controller gains while
/// the real-time loop runs (a triple buffer).
///
/// Three slots: the producer owns one ("back"), the consumer owns one ("front"), and the third
/// ("middle") is in transit. `publish` copies the value into the back slot and atomically swaps
/// back and middle, marking the middle as fresh; `poll` swaps front and middle only if the
/// middle is fresh. Each slot is touched by one thread at a time, and ownership changes hands
/// only through the exchange on `middle_` (release by the producer, acquire by the consumer),
/// so the payload needs no lock and has no data race. Neither side ever waits: the producer
/// overwrites an unread value (the consumer sees the newest), the consumer sees nothing new
/// until the next publish. `poll` is wait-free, noexcept and allocation-free (T must be
/// trivially copyable, as the gains structs are).

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace hydrosteer::rt {

template <class T>
class GainMailbox {
  static_assert(std::is_trivially_copyable_v<T>, "the payload is copied by value");

 public:
  GainMailbox() = default;
  explicit GainMailbox(const T& initial) noexcept { slots_.fill(initial); }
  GainMailbox(const GainMailbox&) = delete;
  GainMailbox& operator=(const GainMailbox&) = delete;

  /// Producer side (non-RT thread): hands over a new value.
  void publish(const T& value) noexcept {
    slots_[back_] = value;
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(previous & kIndexMask);
  }

  /// Consumer side (RT thread): the newest published value if there is one not yet taken,
  /// otherwise nullptr. The pointer stays valid until the next `poll`.
  [[nodiscard]] const T* poll() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return nullptr;
    const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = static_cast<std::uint8_t>(previous & kIndexMask);
    return &slots_[front_];
  }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;

  std::array<T, 3> slots_{};
  alignas(64) std::atomic<std::uint8_t> middle_{1};
  alignas(64) std::uint8_t back_ = 0;   // producer's slot
  alignas(64) std::uint8_t front_ = 2;  // consumer's slot
};

}  // namespace hydrosteer::rt
