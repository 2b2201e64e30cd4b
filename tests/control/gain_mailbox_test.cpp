#include "hydrosteer/rt/gain_mailbox.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "hydrosteer/control/pid.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

TEST(GainMailbox, DeliversOnlyFreshValuesAndTheNewest) {
  GainMailbox<control::PidGains> box;
  EXPECT_EQ(box.poll(), nullptr);
  control::PidGains g;
  g.proportional_V_per_m = 1.0;
  box.publish(g);
  g.proportional_V_per_m = 2.0;
  box.publish(g);  // overwrites the unread 1.0
  const control::PidGains* got = box.poll();
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->proportional_V_per_m, 2.0);
  EXPECT_EQ(box.poll(), nullptr);
}

/// A payload whose fields must always be consistent: a torn read (half old, half new)
/// would show up as a mismatch.
struct Stamped {
  std::uint64_t sequence;
  double values[16];
};

TEST(GainMailbox, TwoThreadsNeverSeeATornOrOlderPayload) {
  GainMailbox<Stamped> box;
  constexpr std::uint64_t kCount = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kCount; ++i) {
      Stamped s{};
      s.sequence = i;
      for (double& v : s.values) v = static_cast<double>(i);
      box.publish(s);
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last = 0, received = 0;
  bool consistent = true, monotonic = true;
  std::size_t allocations = 0;
  {
    hydrosteer::testing::AllocationScope scope;  // the consumer (RT side) allocates nothing
    while (true) {
      const bool finished = done.load(std::memory_order_acquire);
      if (const Stamped* s = box.poll()) {
        ++received;
        for (double v : s->values) consistent &= v == static_cast<double>(s->sequence);
        monotonic &= s->sequence > last;
        last = s->sequence;
      } else if (finished) {
        break;
      }
    }
    allocations = scope.allocations();
  }
  producer.join();
  EXPECT_TRUE(consistent);
  EXPECT_TRUE(monotonic);
  EXPECT_EQ(last, kCount);  // the final value always arrives
  EXPECT_GT(received, 0U);
  EXPECT_EQ(allocations, 0U);
}

}  // namespace
}  // namespace hydrosteer::rt
