#pragma once
/// \file
/// Counts heap allocations and bytes on the calling thread while a meter is alive, so the
/// benchmarks can report "allocations per iteration" and the peak heap a run needs.
/// The counting operator new/delete replacements live in allocation_meter.cpp (linked only into
/// the benchmark executable). Bytes are counted as malloc_usable_size of each block, on
/// allocation and on release, so live and peak figures are consistent with what the allocator
/// actually hands out.

#include <cstddef>

namespace hydrosteer::bench {

class AllocationMeter {
 public:
  AllocationMeter() noexcept;
  ~AllocationMeter();
  AllocationMeter(const AllocationMeter&) = delete;
  AllocationMeter& operator=(const AllocationMeter&) = delete;

  /// Allocations made on this thread since construction.
  [[nodiscard]] std::size_t allocations() const noexcept;
  /// Bytes allocated on this thread since construction (released blocks still count).
  [[nodiscard]] std::size_t allocated_bytes() const noexcept;
  /// Highest live heap on this thread since construction, above the level at construction.
  [[nodiscard]] std::size_t peak_live_bytes() const noexcept;

 private:
  std::size_t allocations_start_;
  std::size_t bytes_start_;
  std::size_t live_start_;
  std::size_t saved_peak_;
};

}  // namespace hydrosteer::bench
