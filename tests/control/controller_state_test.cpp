// The contract of control/controller_state.hpp, for every controller that has it: state()
// holds everything a good sample's update reads, so a fresh controller given another's state
// continues bit for bit; and ABSMC-DO's hold_switching freezes eps sgn(s).
#include "hydrosteer/control/controller_state.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hydrosteer/control/abc.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/arc_leso.hpp"
#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {
namespace {

static_assert(ControllerWithState<Abc>);
static_assert(ControllerWithState<AbsmcDo>);
static_assert(ControllerWithState<ArcLeso>);
static_assert(ControllerWithState<Pid>);
static_assert(ControllerWithState<Proportional>);
static_assert(SwitchingHoldable<AbsmcDo>);

constexpr double kPeriod_s = 1.0e-3;

/// A plausible sample stream: the piston following a 1 Hz sine with load pressure.
Measurement sample(int k) {
  const double t = k * kPeriod_s;
  Measurement m;
  m.time_s = t;
  m.position_m = 0.02 * std::sin(2.0 * M_PI * t) + 1e-4 * std::sin(37.0 * t);
  m.pressure1_Pa = 7.0e6 + 1.5e6 * std::sin(2.0 * M_PI * t + 0.3);
  m.pressure2_Pa = 7.0e6 - 1.5e6 * std::sin(2.0 * M_PI * t + 0.3);
  m.true_velocity_m_per_s = 0.04 * M_PI * std::cos(2.0 * M_PI * t);
  m.true_acceleration_m_per_s2 = -0.08 * M_PI * M_PI * std::sin(2.0 * M_PI * t);
  return m;
}

ReferenceSample reference(int k) {
  const double w = 2.0 * M_PI, t = k * kPeriod_s;
  return {0.02 * std::sin(w * t), 0.02 * w * std::cos(w * t), -0.02 * w * w * std::sin(w * t),
          -0.02 * w * w * w * std::cos(w * t)};
}

template <class C>
void continues_bit_for_bit(const C& prototype) {
  C first = prototype;
  first.reset();
  for (int k = 0; k < 300; ++k) (void)first.update(sample(k), reference(k));
  C second = prototype;
  second.reset();
  second.set_state(first.state());
  for (int k = 300; k < 320; ++k) {
    const Command a = first.update(sample(k), reference(k));
    const Command b = second.update(sample(k), reference(k));
    ASSERT_EQ(a.voltage_V, b.voltage_V) << "tick " << k;
    ASSERT_EQ(first.state(), second.state()) << "tick " << k;
  }
  // And the state is not empty of meaning: a different state changes the next command.
  if constexpr (C::kStateSize > 0) {
    C third = prototype;
    third.reset();
    auto x = first.state();
    for (double& v : x) v = v * 1.01 + 1e-3;
    third.set_state(x);
    C fourth = first;
    EXPECT_NE(third.update(sample(320), reference(320)).voltage_V,
              fourth.update(sample(320), reference(320)).voltage_V);
  }
}

TEST(ControllerState, AFreshControllerGivenTheStateContinuesBitForBit) {
  const model::PlantParameters plant;
  continues_bit_for_bit(AbsmcDo(AbsmcDoGains{}, plant, kPeriod_s));
  AbsmcDoGains ideal;
  ideal.state_acquisition = StateAcquisition::kDifferentiator;
  continues_bit_for_bit(AbsmcDo(ideal, plant, kPeriod_s));
  PidGains pid;
  pid.proportional_V_per_m = 300.0;
  pid.integral_V_per_m_s = 40.0;
  pid.derivative_V_s_per_m = 1.5;
  continues_bit_for_bit(Pid(pid, kPeriod_s));
  continues_bit_for_bit(Proportional(ProportionalGains{}, kPeriod_s));
  continues_bit_for_bit(ArcLeso(ArcLesoGains{}, plant, kPeriod_s));
  continues_bit_for_bit(Abc(AbcGains{}, plant, kPeriod_s));
  AbcGains classical;  // the state regressors and no dead zone: every estimate moves each step
  classical.adaptation_regressor = AdaptationRegressor::kState;
  classical.adaptation_dead_zone_m_per_s2 = 0.0;
  continues_bit_for_bit(Abc(classical, plant, kPeriod_s));
}

TEST(ControllerState, HoldSwitchingFreezesEpsSgnSAtTheLastUpdatesValue) {
  const model::PlantParameters plant;
  AbsmcDoGains g;
  g.switching_gain_m_per_s3 = 50.0;
  AbsmcDo c(g, plant, kPeriod_s);
  for (int k = 0; k < 200; ++k) (void)c.update(sample(k), reference(k));
  const auto x = c.state();
  constexpr std::size_t kSwitching = 10;  // "switching_m_per_s3" in kSignalNames
  const double before = c.signals()[kSwitching];
  ASSERT_EQ(std::abs(before), 50.0);
  EXPECT_TRUE(c.hold_switching(true));
  // A reference far on the other side flips sgn(s), but the held term stays.
  ReferenceSample far = reference(200);
  far.position_m += std::copysign(0.01, before);  // ds/de1 > 0: e1 against sgn(s)
  c.set_state(x);
  (void)c.update(sample(200), far);
  EXPECT_EQ(c.signals()[kSwitching], before);
  EXPECT_TRUE(c.hold_switching(false));
  c.set_state(x);
  (void)c.update(sample(200), far);
  EXPECT_EQ(c.signals()[kSwitching], -before);
  // A boundary-layer sign has no jump to hold.
  AbsmcDoGains smooth = g;
  smooth.sign_function = SignFunction::kBoundaryLayer;
  AbsmcDo s(smooth, plant, kPeriod_s);
  EXPECT_FALSE(s.hold_switching(true));
}

}  // namespace
}  // namespace hydrosteer::control
