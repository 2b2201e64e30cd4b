#include "hydrosteer/rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

TEST(SpscRing, RoundsUpToAPowerOfTwoAndRefusesWhenFull) {
  SpscRing<int> ring(5);
  EXPECT_EQ(ring.capacity(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(99));  // full: refused, not overwritten
  int value = -1;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(ring.try_pop(value));
    EXPECT_EQ(value, i);
  }
  EXPECT_FALSE(ring.try_pop(value));
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
}

TEST(SpscRing, PushAndPopAllocateNothing) {
  SpscRing<double> ring(64);
  double out = 0.0;
  hydrosteer::testing::AllocationScope scope;
  for (int round = 0; round < 1000; ++round) {
    ASSERT_TRUE(ring.try_push(round));
    ASSERT_TRUE(ring.try_pop(out));
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

struct Payload {
  std::uint64_t sequence;
  double values[8];
};

TEST(SpscRing, TwoThreadsLoseNothingAndKeepTheOrder) {
  SpscRing<Payload> ring(256);
  constexpr std::uint64_t kCount = 300000;
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i) {
      Payload p{};
      p.sequence = i;
      for (double& v : p.values) v = static_cast<double>(i);
      while (!ring.try_push(p)) {
        ++refused;  // the consumer is behind: retry (the loop would count a loss instead)
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0;
  bool consistent = true;
  Payload p{};
  while (expected < kCount) {
    if (!ring.try_pop(p)) {
      std::this_thread::yield();
      continue;
    }
    consistent &= p.sequence == expected;
    for (double v : p.values) consistent &= v == static_cast<double>(p.sequence);
    ++expected;
  }
  producer.join();
  EXPECT_TRUE(consistent);
  EXPECT_EQ(expected, kCount);
}

}  // namespace
}  // namespace hydrosteer::rt
