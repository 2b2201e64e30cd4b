#include "support/allocation_meter.hpp"

#include <malloc.h>

#include <cstdlib>
#include <new>

namespace {
// Thread-local: the batch benchmarks allocate on several threads at once, and a shared atomic
// counter would add contention to what is being measured.
thread_local std::size_t t_allocations = 0;
thread_local std::size_t t_allocated_bytes = 0;
thread_local std::size_t t_live_bytes = 0;
thread_local std::size_t t_peak_live_bytes = 0;

void note_allocation(void* p) noexcept {
  const std::size_t size = malloc_usable_size(p);
  ++t_allocations;
  t_allocated_bytes += size;
  t_live_bytes += size;
  if (t_live_bytes > t_peak_live_bytes) t_peak_live_bytes = t_live_bytes;
}

void note_release(void* p) noexcept {
  if (p == nullptr) return;
  const std::size_t size = malloc_usable_size(p);
  // A block released on another thread than its allocation: clamp instead of wrapping around.
  t_live_bytes = t_live_bytes >= size ? t_live_bytes - size : 0;
}

void* allocate(std::size_t size) {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  note_allocation(p);
  return p;
}

void* allocate_aligned(std::size_t size, std::align_val_t alignment) {
  const auto a = static_cast<std::size_t>(alignment);
  const std::size_t rounded = (size + a - 1) / a * a;
  void* p = std::aligned_alloc(a, rounded == 0 ? a : rounded);
  if (p == nullptr) throw std::bad_alloc();
  note_allocation(p);
  return p;
}

void release(void* p) noexcept {
  note_release(p);
  std::free(p);
}
}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, std::align_val_t a) { return allocate_aligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return allocate_aligned(size, a); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p != nullptr) note_allocation(p);
  return p;
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }

namespace hydrosteer::bench {

AllocationMeter::AllocationMeter() noexcept
    : allocations_start_(t_allocations),
      bytes_start_(t_allocated_bytes),
      live_start_(t_live_bytes),
      saved_peak_(t_peak_live_bytes) {
  t_peak_live_bytes = t_live_bytes;
}

AllocationMeter::~AllocationMeter() {
  if (saved_peak_ > t_peak_live_bytes) t_peak_live_bytes = saved_peak_;
}

std::size_t AllocationMeter::allocations() const noexcept {
  return t_allocations - allocations_start_;
}

std::size_t AllocationMeter::allocated_bytes() const noexcept {
  return t_allocated_bytes - bytes_start_;
}

std::size_t AllocationMeter::peak_live_bytes() const noexcept {
  return t_peak_live_bytes - live_start_;
}

}  // namespace hydrosteer::bench
