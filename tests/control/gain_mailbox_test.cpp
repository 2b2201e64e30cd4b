#include "hydrosteer/rt/gain_mailbox.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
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

namespace hydrosteer::rt {
namespace {

TEST(GainMailbox, RealTimeLoopPicksUpNewPidGainsWithoutABump) {
  // The RT side polls once per period and hands fresh gains to the controller; the PID's
  // bumpless re-initialisation keeps the output continuous across the switch.
  control::Pid pid(control::PidGains{}, 1.0e-3);
  GainMailbox<control::PidGains> box;
  control::Measurement m;
  m.pressure1_Pa = m.pressure2_Pa = 7.5e6;
  control::ReferenceSample r;
  r.position_m = 1.0e-3;
  double previous = pid.update(m, r).voltage_V;
  double largest_step = 0.0;
  for (int k = 1; k < 400; ++k) {
    if (k == 200) {
      control::PidGains stiffer;
      stiffer.proportional_V_per_m = 4000.0;
      box.publish(stiffer);  // in a real system: from the non-RT thread
    }
    if (const control::PidGains* g = box.poll()) {
      ASSERT_TRUE(pid.set_gains(*g));
    }
    m.position_m += 1.0e-7;  // slow creep towards the reference
    const double u = pid.update(m, r).voltage_V;
    largest_step = std::max(largest_step, std::abs(u - previous));
    previous = u;
  }
  EXPECT_EQ(pid.gains().proportional_V_per_m, 4000.0);
  // Without the re-initialisation the switch would jump by (4000 - 1500) * e ~ 2.5 V.
  EXPECT_LT(largest_step, 0.1);
}

}  // namespace
}  // namespace hydrosteer::rt
