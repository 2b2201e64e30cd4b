#pragma once
/// \file
/// A preallocated lock-free single-producer / single-consumer ring (Lamport's queue with
/// cached indices). The real-time loop is the producer; the log writer thread the consumer.
///
/// Capacity is a power of two fixed at construction (the only allocation). `try_push` and
/// `try_pop` are wait-free, noexcept and allocation-free: the producer never blocks on a slow
/// writer; a full ring refuses the record and the producer counts it as lost (a reported
/// failure, never a silent gap). Each index is written by one side only and published with
/// release/acquire, so the payload needs no lock.

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>

namespace hydrosteer::rt {

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "the payload is copied by value");

 public:
  /// Rounds `min_capacity` up to a power of two (>= 2). Throws std::invalid_argument for 0 or
  /// a capacity beyond 2^30 records.
  explicit SpscRing(std::size_t min_capacity) {
    if (min_capacity == 0 || min_capacity > (std::size_t{1} << 30)) {
      throw std::invalid_argument("log ring capacity must lie in [1, 2^30] records");
    }
    capacity_ = std::bit_ceil(std::max<std::size_t>(min_capacity, 2));
    mask_ = capacity_ - 1;
    slots_ = std::make_unique<T[]>(capacity_);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }

  /// Producer: false when the ring is full (the value is not stored).
  [[nodiscard]] bool try_push(const T& value) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= capacity_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= capacity_) return false;
    }
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: false when the ring is empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Records in the ring now (approximate while both sides run).
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }

 private:
  std::size_t capacity_ = 0;
  std::size_t mask_ = 0;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // written by the producer
  std::uint64_t tail_cache_ = 0;                    // producer's view of tail_
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  std::uint64_t head_cache_ = 0;                    // consumer's view of head_
};

}  // namespace hydrosteer::rt
