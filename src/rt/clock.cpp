#include "hydrosteer/rt/clock.hpp"

#include <cerrno>
#include <ctime>

namespace hydrosteer::rt {

std::int64_t monotonic_now_ns() noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return timespec_to_ns(now);
}

std::int64_t thread_cpu_time_ns() noexcept {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return timespec_to_ns(now);
}

void sleep_until_ns(std::int64_t deadline_ns) noexcept {
  const timespec deadline = ns_to_timespec(deadline_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

}  // namespace hydrosteer::rt
