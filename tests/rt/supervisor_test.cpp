#include "hydrosteer/rt/supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

constexpr double kPeriod = 1.0e-3;
constexpr double kSupply = 15.0e6;

/// Pressures that change a little every tick (a stuck check must not see them as stuck).
ReadResult healthy(double position_m, int k) {
  ReadResult r;
  r.measurement.position_m = position_m;
  r.measurement.pressure1_Pa = 0.5 * kSupply + 10.0 * k;
  r.measurement.pressure2_Pa = 0.5 * kSupply - 10.0 * k;
  return r;
}

/// Feeds `make(k)` for ticks 0..n-1 with command 1 V; returns the first tick whose output is
/// not the command (-1 if none).
template <class Make>
std::int64_t first_override(Supervisor& s, int n, Make make) {
  for (int k = 0; k < n; ++k) {
    const ReadResult r = make(k);
    const double out = s.check({k, &r, 0, 0, 1.0, 0});
    if (out != 1.0) return k;
  }
  return -1;
}

/// A slow ramp 1 mm/s that changes every sample (no check should fire on it).
ReadResult moving(int k) { return healthy(1.0e-6 * k, k); }

TEST(Supervisor, PassesAHealthyRunUntouched) {
  SupervisorSettings settings;
  settings.stuck_ticks = 50;
  Supervisor s(settings, {}, kPeriod, 0.0);
  hydrosteer::testing::AllocationScope scope;
  EXPECT_EQ(first_override(s, 2000, moving), -1);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_FALSE(s.faulted());
}

struct Case {
  const char* name;
  std::uint32_t reason;
  std::int64_t expected_tick;
  ReadResult (*make)(int k);
  SupervisorSettings settings;
};

TEST(Supervisor, EachCheckLatchesItsReasonAtTheStatedTick) {
  SupervisorSettings stuck;
  stuck.stuck_ticks = 20;
  SupervisorSettings with_defaults;
  SupervisorSettings chamber;
  chamber.max_chamber_pressure_fraction = 1.2;
  SupervisorSettings first_bad_latches;
  first_bad_latches.max_bad_samples = 0;
  const Case cases[] = {
      {"envelope", kReasonPositionEnvelope, 100,
       [](int k) { return healthy(k < 100 ? 1e-6 * k : 0.076, k); }, with_defaults},
      {"velocity", kReasonVelocity, 105,
       // 0.5 m/s from tick 100 (under the 2 m/s jump limit): the 10-tick difference exceeds
       // 0.25 m/s at the 5th moving tick ((1e-5 + 5 * 4.99e-4) / 0.01 s = 0.2505 m/s)
       [](int k) { return healthy(k < 100 ? 1e-6 * k : 1e-4 + 5.0e-4 * (k - 100), k); },
       with_defaults},
      {"chamber pressure", kReasonChamberPressure, 50,
       [](int k) {
         // 1.25 p_s = 18.75 MPa: above the limit, inside the sensor's 20 MPa range (a reading
         // beyond the range is a bad sample, ridden through for max_bad_samples ticks).
         ReadResult r = moving(k);
         if (k >= 50) r.measurement.pressure1_Pa = 1.25 * kSupply;
         return r;
       },
       chamber},
      {"supply", kReasonSupplyPressure, 50,
       [](int k) {
         ReadResult r = moving(k);
         if (k >= 50) r.measurement.pressure1_Pa = r.measurement.pressure2_Pa = 0.2 * kSupply;
         return r;
       },
       with_defaults},
      {"nan", kReasonSensorNonFinite, 30,
       [](int k) {
         ReadResult r = moving(k);
         if (k == 30) r.measurement.pressure2_Pa = std::numeric_limits<double>::quiet_NaN();
         return r;
       },
       first_bad_latches},
      {"nan run", kReasonSensorNonFinite, 33,  // 3 ridden through (max_bad_samples), the 4th
       [](int k) {
         ReadResult r = moving(k);
         if (k >= 30) r.measurement.position_m = std::numeric_limits<double>::quiet_NaN();
         return r;
       },
       with_defaults},
      {"out of range", kReasonSensorOutOfRange, 30,
       [](int k) {
         ReadResult r = moving(k);
         if (k == 30) r.measurement.pressure1_Pa = -1.0;
         return r;
       },
       first_bad_latches},
      {"stuck", kReasonSensorStuck, 60,
       [](int k) { return healthy(k < 40 ? 1e-6 * k : 40e-6, k); }, stuck},
      {"rate", kReasonSensorRate, 70,
       [](int k) { return healthy(1e-6 * k + (k >= 70 ? 0.005 : 0.0), k); }, with_defaults},
      {"link", kReasonLinkLoss, 83,
       [](int k) {
         ReadResult r = moving(k);
         if (k >= 80) {
           r.flags = kMeasurementStale;
           r.stale_ticks = static_cast<std::uint32_t>(k - 79);
         }
         return r;
       },
       with_defaults},
      {"backend", kReasonBackend, 10,
       [](int k) {
         ReadResult r = moving(k);
         if (k == 10) r.flags = kDeviceError;
         return r;
       },
       with_defaults},
  };
  for (const Case& c : cases) {
    Supervisor s(c.settings, {}, kPeriod, 0.0);
    EXPECT_EQ(first_override(s, 300, c.make), c.expected_tick) << c.name;
    EXPECT_NE(s.reasons() & c.reason, 0u) << c.name;
    EXPECT_EQ(s.fault_tick(), c.expected_tick) << c.name;
    EXPECT_EQ(s.state(), SupervisorState::kSafe) << c.name;
  }
}

TEST(Supervisor, AFrozenPositionSensorIsCaughtByDefault) {
  // Default settings (issue 22 item 9: stuck_ticks was 0, a frozen sensor was never caught):
  // the reading freezes at tick 100 while the valve is commanded 1 V open.
  Supervisor s(SupervisorSettings{}, {}, kPeriod, 0.0);
  const std::int64_t latched = first_override(
      s, 1000, [](int k) { return healthy(k < 100 ? 1e-5 * k : 1e-3, k); });
  EXPECT_EQ(latched, 100 + SupervisorSettings{}.stuck_ticks);
  EXPECT_EQ(s.first_reason(), kReasonSensorStuck);
}

TEST(Supervisor, APistonAtRestBehindAQuantisingSensorIsNotStuck) {
  // The same unchanging reading with the valve (about) closed: a piston at rest reads one value.
  Supervisor s(SupervisorSettings{}, {}, kPeriod, 0.0);
  for (int k = 0; k < 5000; ++k) {
    const ReadResult r = healthy(2.0e-3, k);
    (void)s.check({k, &r, 0, 0, 0.05, 0});
  }
  EXPECT_FALSE(s.faulted()) << reason_name(s.first_reason());
}

TEST(Supervisor, CountsEveryStaleTick) {
  Supervisor s(SupervisorSettings{}, {}, kPeriod, 0.0);
  int stale = 0;
  for (int k = 0; k < 100; ++k) {
    ReadResult r = moving(k);
    if (k % 10 == 3) {  // one stale tick in ten: ridden through
      r.flags = kMeasurementStale;
      r.stale_ticks = 1;
      ++stale;
    }
    (void)s.check({k, &r, 0, 0, 1.0, 0});
  }
  EXPECT_EQ(s.stale_samples(), stale);
  EXPECT_FALSE(s.faulted());
}

TEST(Supervisor, AStallBeyondTheLimitIsAnOverrunFault) {
  SupervisorSettings settings;
  settings.max_stall_s = 0.004;
  Supervisor s(settings, {}, kPeriod, 0.0);
  const ReadResult r = healthy(0.0, 0);
  EXPECT_EQ(s.check({0, &r, 0, 0, 1.0, 3'900'000}), 1.0);
  EXPECT_EQ(s.check({1, &r, 0, 0, 1.0, 4'100'000}), 0.0);
  EXPECT_EQ(s.first_reason(), kReasonOverrun);
}

TEST(Supervisor, RidesThroughUpToMaxBadSamplesInARowAndCountsThem) {
  // Bursts of 1, 2 and 3 bad samples (NaN, out of range, a controller's dropped sample) with
  // good ones between: the controller's (held) command passes; a 4th in a row latches.
  Supervisor s({}, {}, kPeriod, 0.0);
  const auto bad = [](int k, int kind) {
    ReadResult r = moving(k);
    if (kind == 0) r.measurement.position_m = std::numeric_limits<double>::quiet_NaN();
    if (kind == 1) r.measurement.pressure2_Pa = 30.0e6;  // above the 20 MPa sensor range
    return r;
  };
  hydrosteer::testing::AllocationScope scope;
  int k = 0;
  int expected_bad = 0;
  for (int burst = 1; burst <= 3; ++burst) {
    for (int i = 0; i < burst; ++i, ++k, ++expected_bad) {
      const ReadResult r = bad(k, i % 3);
      const std::uint8_t fault =
          i % 3 == 2 ? static_cast<std::uint8_t>(control::Fault::kOutOfRangeMeasurement) : 0;
      EXPECT_EQ(s.check({k, &r, 0, fault, 1.0, 0}), 1.0) << "burst " << burst << " #" << i;
    }
    EXPECT_EQ(s.consecutive_bad_samples(), burst);
    for (int i = 0; i < 5; ++i, ++k) {
      const ReadResult r = moving(k);
      EXPECT_EQ(s.check({k, &r, 0, 0, 1.0, 0}), 1.0);
    }
    EXPECT_EQ(s.consecutive_bad_samples(), 0);
  }
  EXPECT_EQ(s.bad_samples(), expected_bad);
  EXPECT_FALSE(s.faulted());
  for (int i = 0; i < 3; ++i, ++k) {
    const ReadResult r = bad(k, 0);
    EXPECT_EQ(s.check({k, &r, 0, 0, 1.0, 0}), 1.0);
  }
  const ReadResult fourth = bad(k, 0);
  EXPECT_EQ(s.check({k, &fourth, 0, 0, 1.0, 0}), 0.0);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(s.first_reason(), kReasonSensorNonFinite);
  EXPECT_EQ(s.fault_tick(), k);
}

TEST(Supervisor, AControllerComputationFaultLatchesAtOnce) {
  Supervisor s({}, {}, kPeriod, 0.0);
  const ReadResult r = healthy(0.0, 0);
  const auto computation = static_cast<std::uint8_t>(control::Fault::kNonFiniteComputation);
  EXPECT_EQ(s.check({0, &r, 0, computation, 0.0, 0}), 0.0);
  EXPECT_EQ(s.first_reason(), kReasonController);
  EXPECT_EQ(s.bad_samples(), 0);
}

TEST(Supervisor, LatchesUntilClearedAndRampsWhenAsked) {
  SupervisorSettings settings;
  settings.safe_ramp_V_per_s = 1000.0;  // 1 V per tick
  settings.max_bad_samples = 0;         // the first bad sample latches
  Supervisor s(settings, {}, kPeriod, 0.0);
  ReadResult r = healthy(0.0, 0);
  EXPECT_EQ(s.check({0, &r, 0, 0, 3.5, 0}), 3.5);
  r.measurement.position_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(s.check({1, &r, 0, 0, 3.5, 0}), 2.5);  // ramping from the last command
  r = healthy(0.0, 2);                              // the condition is gone: still latched
  EXPECT_EQ(s.state(), SupervisorState::kRamping);
  EXPECT_EQ(s.check({2, &r, 0, 0, 3.5, 0}), 1.5);
  EXPECT_EQ(s.check({3, &r, 0, 0, 3.5, 0}), 0.5);
  EXPECT_EQ(s.check({4, &r, 0, 0, 3.5, 0}), 0.0);
  EXPECT_EQ(s.state(), SupervisorState::kSafe);
  EXPECT_EQ(s.check({100, &r, 0, 0, 3.5, 0}), 0.0);
  EXPECT_EQ(s.fault_tick(), 1);
  EXPECT_EQ(s.first_reason(), kReasonSensorNonFinite);
  s.clear();
  EXPECT_FALSE(s.faulted());
  EXPECT_EQ(s.check({101, &r, 0, 0, 3.5, 0}), 3.5);
}

TEST(Supervisor, RefusesAnEmptyEnvelope) {
  SupervisorSettings settings;
  settings.envelope_margin_m = 0.09;  // half stroke is 0.08 m
  EXPECT_THROW(Supervisor(settings, {}, kPeriod, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::rt
