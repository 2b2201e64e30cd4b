#include "hydrosteer/control/proportional.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace hydrosteer::control {
namespace {

constexpr double kPeriod_s = 1.0e-3;

TEST(Proportional, CommandsTowardsTheReferenceAndSaturates) {
  Proportional p({100.0, 10.0}, kPeriod_s);
  Measurement m;
  m.pressure1_Pa = m.pressure2_Pa = 7.5e6;
  ReferenceSample r;
  r.position_m = 0.01;
  EXPECT_DOUBLE_EQ(p.update(m, r).voltage_V, 1.0);
  r.position_m = 1.0;
  m.position_m = 0.5;
  const Command c = p.update(m, r);
  EXPECT_DOUBLE_EQ(c.voltage_V, 10.0);
  EXPECT_TRUE(c.saturated);
}

TEST(Proportional, NonFiniteMeasurementNullsTheValveAndFaults) {
  Proportional p(ProportionalGains{}, kPeriod_s);
  Measurement m;
  m.position_m = std::numeric_limits<double>::quiet_NaN();
  const Command c = p.update(m, ReferenceSample{});
  EXPECT_EQ(c.voltage_V, 0.0);
  EXPECT_EQ(c.fault, Fault::kNonFiniteMeasurement);
}

TEST(Proportional, KnowsItsControlPeriodAndRejectsANonPositiveOne) {
  EXPECT_EQ(Proportional(ProportionalGains{}, 2.0e-3).control_period_s(), 2.0e-3);
  EXPECT_THROW(Proportional(ProportionalGains{}, 0.0), std::invalid_argument);
  EXPECT_THROW(Proportional(ProportionalGains{}, std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::control
