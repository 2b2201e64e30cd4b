#include "hydrosteer/rt/clock.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace hydrosteer::rt {
namespace {

// Every period, deadline and timeout in the runtime passes through seconds_to_ns: it gives the
// nearest nanosecond, where a cast would truncate (a period of 2/3 ms is 666666.67 ns: a cast
// makes it 666666 ns, and the loop's deadlines would drift 2 ns early every three periods).
TEST(Clock, SecondsToNanosecondsRoundsToTheNearest) {
  EXPECT_EQ(seconds_to_ns(1.0e-3), 1'000'000);
  EXPECT_EQ(seconds_to_ns(0.3), 300'000'000);
  EXPECT_EQ(seconds_to_ns(1.0 / 3.0e3), 333'333);  // 333333.33 ns
  EXPECT_EQ(seconds_to_ns(2.0 / 3.0e3), 666'667);  // 666666.67 ns: up, where a cast goes down
  EXPECT_EQ(seconds_to_ns(0.0), 0);
  EXPECT_EQ(seconds_to_ns(-2.5e-9), -3);  // half away from zero, as std::llround
  EXPECT_EQ(seconds_to_ns(10'000.0), 10'000 * kNanosecondsPerSecond);
}

TEST(Clock, TimespecConversionsAreInverse) {
  for (const std::int64_t ns : {std::int64_t{0}, std::int64_t{999'999'999}, kNanosecondsPerSecond,
                                std::int64_t{86'400} * kNanosecondsPerSecond + 123}) {
    const timespec t = ns_to_timespec(ns);
    EXPECT_GE(t.tv_nsec, 0);
    EXPECT_LT(t.tv_nsec, kNanosecondsPerSecond);
    EXPECT_EQ(timespec_to_ns(t), ns);
  }
  const timespec t = ns_to_timespec(1'500'000'000);
  EXPECT_EQ(t.tv_sec, 1);
  EXPECT_EQ(t.tv_nsec, 500'000'000);
}

TEST(Clock, MonotonicTimeDoesNotGoBackAndSleepUntilWaitsForTheDeadline) {
  const std::int64_t start = monotonic_now_ns();
  const std::int64_t deadline = start + seconds_to_ns(2.0e-3);
  sleep_until_ns(deadline);
  const std::int64_t woke = monotonic_now_ns();
  EXPECT_GE(woke, deadline);
  EXPECT_GE(thread_cpu_time_ns(), 0);
}

}  // namespace
}  // namespace hydrosteer::rt
