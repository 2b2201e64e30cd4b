// ABSMC-DO: the corrected law and the ESO, on the design model itself (where the compound
// disturbance is known exactly) and on the simulated rig.

#include "hydrosteer/control/absmc_do.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "closed_loop_support.hpp"
#include "hydrosteer/control/extended_state_observer.hpp"

namespace hydrosteer::control {
namespace {

constexpr double kAbsmcPeriod_s = 1.0e-3;

TEST(ExtendedStateObserver, SemiImplicitStepIsStableWherePlainEulerDiverges) {
  // Plant of the observer: s' = phi + D with D = 300 m/s^3 constant, phi = 0, s exact.
  // beta1 T = 4: explicit Euler's z1 multiplier 1 - beta1 T = -3 diverges; the semi-implicit
  // step converges to D (the fixed point is exact: z1 = s, fal(0) = 0, z2 = D).
  const ObserverGains g;  // paper: beta1 = 4000, beta2 = 8000, a = 0.05, delta = 0.1
  const double D = 300.0;
  ExtendedStateObserver observer(g, kAbsmcPeriod_s, 1);
  double s = 0.0, z1 = 0.0, z2 = 0.0;  // z1, z2: a naive explicit-Euler copy
  observer.prime(s);
  bool euler_diverged = false;
  for (int k = 0; k < 3000; ++k) {
    observer.propagate(s, 0.0);
    const double e = z1 - s;
    const double z1_next = z1 + kAbsmcPeriod_s * (z2 - g.beta1_per_s * e);
    z2 += kAbsmcPeriod_s * (-g.beta2 * fal(e, g.fal_exponent, g.fal_linear_width));
    z1 = z1_next;
    euler_diverged |= !(std::abs(z1) < 1e12);
    s += kAbsmcPeriod_s * D;
  }
  EXPECT_NEAR(observer.z2(), D, 0.01 * D);
  EXPECT_TRUE(euler_diverged);
}

/// Closed loop of AbsmcDo (ideal state acquisition) with the third-order design model
///   x1' = x2, x2' = x3, x3' = f0(x) + g0 u + D
/// integrated exactly enough (100 Euler sub-steps per period) with u held; p1 = p2 so that
/// g0 is the same for both signs of u. D is injected, so z2 must converge to it.
struct DesignModelLoop {
  model::PlantParameters parameters;
  model::DesignModel design = model::DesignModel::from(parameters);
  double x1 = 0.0, x2 = 0.0, x3 = 0.0;
  double period_s = kAbsmcPeriod_s;
  double amplitude_m = 0.02;  ///< reference: amplitude_m sin(2 pi t)
  int tick = 0;
  std::vector<double> z2;  ///< the controller's z2 at every tick

  template <class Disturbance>
  void run(AbsmcDo& controller, int ticks, Disturbance D, double& max_error, double settle_s) {
    for (int k = 0; k < ticks; ++k, ++tick) {
      const double t = tick * period_s;
      Measurement m;
      m.position_m = x1;
      m.pressure1_Pa = m.pressure2_Pa = 0.5 * parameters.fluid.supply_pressure_Pa;
      m.true_velocity_m_per_s = x2;
      m.true_acceleration_m_per_s2 = x3;
      const double w = 2.0 * std::numbers::pi;
      const double A = amplitude_m;
      const ReferenceSample r{A * std::sin(w * t), A * w * std::cos(w * t),
                              -A * w * w * std::sin(w * t), -A * w * w * w * std::cos(w * t)};
      const double u = controller.update(m, r).voltage_V;
      z2.push_back(controller.signals()[5]);
      if (t > settle_s) max_error = std::max(max_error, std::abs(r.position_m - x1));
      const int n = 100;
      const double h = period_s / n;
      for (int i = 0; i < n; ++i) {
        const double jerk = design.drift(x1, x2, x3) + design.input_gain(u, 0.0) * u + D(t + i * h);
        x1 += h * x2;
        x2 += h * x3;
        x3 += h * jerk;
      }
    }
  }
};

TEST(AbsmcDo, ObserverConvergesToAnInjectedDisturbanceOnTheDesignModel) {
  // D = 2000 m/s^3 corresponds to g0 * 0.13 V: an unknown valve offset of that size. The
  // sampled loop itself makes the ESO see a residual (the zero-order hold cannot cancel
  // theta2 x2 within a period), identical with and without D; so z2(D) - z2(0) is compared
  // with D. The ESO's slow pole (about 18 rad/s for the paper's gains, docs) has decayed by
  // e^-18 after 1 s.
  constexpr double D = 2000.0;
  AbsmcDoGains gains;
  gains.state_acquisition = StateAcquisition::kIdeal;
  const auto run = [&](double injected, double& max_error) {
    AbsmcDo controller(gains, model::PlantParameters{}, kAbsmcPeriod_s);
    DesignModelLoop loop;
    loop.run(controller, 3000, [injected](double) { return injected; }, max_error, 1.0);
    return loop.z2;
  };
  double error_with = 0.0, error_without = 0.0;
  const std::vector<double> with = run(D, error_with), without = run(0.0, error_without);
  double worst = 0.0;
  for (std::size_t k = 1000; k < with.size(); ++k) {
    worst = std::max(worst, std::abs(with[k] - without[k] - D));
  }
  EXPECT_LT(worst, 0.01 * D);
  EXPECT_LT(error_with, 1.0e-4);
}

TEST(AbsmcDo, WithoutTheObserverTheSameDisturbanceCausesAnOffset) {
  // The control of the test above: with beta2 tiny the ESO cannot learn D, and D shows up
  // as a tracking error many times larger: the observer is what removes it.
  AbsmcDoGains gains;
  gains.state_acquisition = StateAcquisition::kIdeal;
  double with_observer = 0.0, without_observer = 0.0;
  {
    AbsmcDo controller(gains, model::PlantParameters{}, kAbsmcPeriod_s);
    DesignModelLoop loop;
    loop.run(controller, 3000, [](double) { return 2000.0; }, with_observer, 1.0);
  }
  gains.beta2 = 1.0e-6;
  {
    AbsmcDo controller(gains, model::PlantParameters{}, kAbsmcPeriod_s);
    DesignModelLoop loop;
    loop.run(controller, 3000, [](double) { return 2000.0; }, without_observer, 1.0);
  }
  EXPECT_GT(without_observer, 10.0 * with_observer);
}

TEST(AbsmcDo, SlidingVariableFollowsTheCorrectedReachingLaw) {
  // In the continuous-time limit (control period 10 us, so the hold is negligible) with
  // D = 0 and the ESO frozen at z2 = 0 (beta2 ~ 0), the corrected law (21) gives
  // s' = -eps sgn(s) - k3 s: s decays at k3 = 40 1/s. The law as printed (eps and k3 swapped)
  // would make s decay at eps = 0.5 1/s plus a switching term of 40 m/s^3.
  AbsmcDoGains gains;
  gains.state_acquisition = StateAcquisition::kIdeal;
  gains.beta2 = 1.0e-9;
  gains.switching_gain_m_per_s3 = 0.0;  // pure exponential reaching for the check
  constexpr double period = 1.0e-5;
  AbsmcDo controller(gains, model::PlantParameters{}, period);
  DesignModelLoop loop;
  loop.period_s = period;
  loop.amplitude_m = 0.0;  // hold position 0 (no saturation: u stays far below 10 V)
  loop.x1 = 1.0e-4;       // start off the surface
  double unused = 0.0;
  loop.run(controller, 1, [](double) { return 0.0; }, unused, 10.0);
  const double s0 = controller.signals()[3];
  const int ticks = 2500;  // 25 ms, one time constant
  loop.run(controller, ticks, [](double) { return 0.0; }, unused, 10.0);
  const double s1 = controller.signals()[3];
  EXPECT_LT(controller.signals()[9], 10.0);  // unsaturated
  const double rate = -std::log(s1 / s0) / (ticks * period);
  EXPECT_NEAR(rate, gains.k3_per_s, 0.05 * gains.k3_per_s);
}

TEST(AbsmcDo, ObserverSeesAForceRampAsTheDesignModelPredicts) {
  // On the simulated rig (ideal state acquisition and ideal sensors, so that D is the true
  // x3' - f0 - g0 u), a load force ramping at 2e4 N/s adds d = -F'/m - 4 beta C_tp F/(m V_t)
  // to D (eq. 8). Compare z2 with and without the ramp at the same instants.
  const double rate_N_per_s = 2.0e4;
  model::PlantParameters p;
  const model::DesignModel design = model::DesignModel::from(p);
  const auto run = [&](bool with_force) {
    testing::RunOptions o;
    o.ideal_sensors = true;
    o.duration_s = 2.3;
    o.record = true;
    if (with_force) {
      sim::SampledForce ramp;
      ramp.start_s = 2.0;
      ramp.sample_period_s = 0.5;
      ramp.forces_N = {0.0, 0.5 * rate_N_per_s};
      o.disturbance.profile = ramp;
      o.disturbance.on_s = 2.0;
      o.disturbance.off_s = 2.5;
    }
    AbsmcDoGains g;
    g.state_acquisition = StateAcquisition::kIdeal;
    return testing::run_tracking(g, o);
  };
  const auto base = run(false), forced = run(true);
  // At t = 2.3 s the force is 6000 N, and the ESO (slow pole ~18 rad/s, 0.3 s = 5.4 time
  // constants) has followed the ramp's step in D; its ramp-following lag is (d'/...) small here.
  const std::size_t k = base.signals.size() - 1;
  const double force = rate_N_per_s * 0.3;
  const double predicted = design.disturbance(force, rate_N_per_s);
  const double observed = forced.signals[k][5] - base.signals[k][5];
  EXPECT_NEAR(observed, predicted, 0.1 * std::abs(predicted));
}

TEST(AbsmcDo, GainReplacementKeepsTheObserverAndRejectsStructuralChanges) {
  AbsmcDo controller(AbsmcDoGains{}, model::PlantParameters{}, kAbsmcPeriod_s);
  AbsmcDoGains other;
  other.k3_per_s = 60.0;
  EXPECT_TRUE(controller.set_gains(other));
  EXPECT_EQ(controller.gains().k3_per_s, 60.0);
  other.observer_substeps = 4;
  EXPECT_FALSE(controller.set_gains(other));
  other.observer_substeps = 1;
  other.beta1_per_s = -1.0;
  EXPECT_FALSE(controller.set_gains(other));
}

}  // namespace
}  // namespace hydrosteer::control
