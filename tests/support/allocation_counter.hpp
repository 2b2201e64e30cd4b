#pragma once
/// \file
/// Counts heap allocations made through operator new while a scope is active, so tests can
/// assert that real-time paths (controller update, plant step, loop tick) allocate nothing.
/// The counting operator new/delete replacements live in allocation_counter.cpp.

#include <cstddef>

namespace hydrosteer::testing {

/// Allocations counted on this thread since the scope began.
class AllocationScope {
 public:
  AllocationScope() noexcept;
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  [[nodiscard]] std::size_t allocations() const noexcept;

 private:
  std::size_t start_;
};

}  // namespace hydrosteer::testing
