#pragma once
/// \file
/// The runtime's clock: integer nanoseconds of CLOCK_MONOTONIC (tick records, deadlines, the
/// HIL link's timestamps). Every conversion between seconds, nanoseconds and `timespec` in the
/// runtime goes through this header, so that a period is rounded the same way everywhere.

#include <cmath>
#include <cstdint>
#include <ctime>

namespace hydrosteer::rt {

inline constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;

/// A duration in seconds as the nearest whole number of nanoseconds.
[[nodiscard]] inline std::int64_t seconds_to_ns(double seconds) noexcept {
  return static_cast<std::int64_t>(
      std::llround(seconds * static_cast<double>(kNanosecondsPerSecond)));
}

/// A `timespec` (as clock_gettime fills it) in nanoseconds.
[[nodiscard]] constexpr std::int64_t timespec_to_ns(const timespec& time) noexcept {
  return static_cast<std::int64_t>(time.tv_sec) * kNanosecondsPerSecond + time.tv_nsec;
}

/// Nanoseconds (>= 0) as a `timespec` (as clock_nanosleep and ppoll take it).
[[nodiscard]] constexpr timespec ns_to_timespec(std::int64_t ns) noexcept {
  timespec time{};
  time.tv_sec = static_cast<time_t>(ns / kNanosecondsPerSecond);
  time.tv_nsec = static_cast<long>(ns % kNanosecondsPerSecond);
  return time;
}

/// CLOCK_MONOTONIC now, in nanoseconds.
[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

/// The calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID), in nanoseconds.
[[nodiscard]] std::int64_t thread_cpu_time_ns() noexcept;

/// Sleeps until the absolute CLOCK_MONOTONIC time `deadline_ns` (clock_nanosleep with
/// TIMER_ABSTIME; retried after a signal interrupts it).
void sleep_until_ns(std::int64_t deadline_ns) noexcept;

}  // namespace hydrosteer::rt
