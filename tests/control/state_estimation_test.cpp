// Each state-acquisition estimator on a known signal, with error bounds derived from its theory.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "hydrosteer/control/kinematic_observer.hpp"
#include "hydrosteer/control/levant_differentiator.hpp"
#include "hydrosteer/control/state_estimator.hpp"

namespace hydrosteer::control {
namespace {

constexpr double kEstimatorPeriod_s = 1.0e-3;
constexpr double kAmplitude = 0.02;
constexpr double kOmega = 2.0 * std::numbers::pi;  // 1 Hz, the nominal reference

double x(double t) { return kAmplitude * std::sin(kOmega * t); }
double v(double t) { return kAmplitude * kOmega * std::cos(kOmega * t); }
double a(double t) { return -kAmplitude * kOmega * kOmega * std::sin(kOmega * t); }

TEST(LevantDifferentiator, ConvergesToTheDerivativeWithinItsSampledAccuracy) {
  // |x''| <= A w^2 = 0.79 m/s^2; L = 2 covers it. Levant (2003): after convergence
  // |z1 - x'| <= mu1 L T; lambda0 L T = 2.2 mm/s is the size of one sgn() kick, so 3 kicks
  // (6.6 mm/s) is a generous bound, and the differentiator must settle within 0.5 s.
  LevantDifferentiator d(2.0, kEstimatorPeriod_s);
  double worst = 0.0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * kEstimatorPeriod_s;
    const double estimate = d.update(x(t));
    if (t > 0.5) worst = std::max(worst, std::abs(estimate - v(t)));
  }
  EXPECT_LT(worst, 3.0 * LevantDifferentiator::kLambda0 * 2.0 * kEstimatorPeriod_s);
}

TEST(LevantDifferentiator, KnownDriftLetsASmallLipschitzConstantFollowALargeAcceleration) {
  // x = g t^2 / 2 with g = 20 m/s^2, far above L = 1. With the exact x'' as the known drift
  // (held exactly, as x''' = 0) nothing is left for the sgn() terms but the start-up transient;
  // without it, z1 can only ramp at about lambda0 L and falls behind by metres per second.
  constexpr double g = 20.0;
  LevantDifferentiator aided(1.0, kEstimatorPeriod_s), plain(1.0, kEstimatorPeriod_s);
  double worst_aided = 0.0, worst_plain = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * kEstimatorPeriod_s;
    const double ea = aided.update(0.5 * g * t * t, g) - g * t;
    const double ep = plain.update(0.5 * g * t * t) - g * t;
    if (t > 0.2) {
      worst_aided = std::max(worst_aided, std::abs(ea));
      worst_plain = std::max(worst_plain, std::abs(ep));
    }
  }
  EXPECT_LT(worst_aided, 3.0 * LevantDifferentiator::kLambda0 * 1.0 * kEstimatorPeriod_s);
  EXPECT_GT(worst_plain, 1.0);
}

TEST(KinematicObserver, TracksVelocityAndRemovesAConstantAccelerationBias) {
  // Acceleration input biased by -10 m/s^2 (a 1000 N load on 100 kg that the force balance
  // does not know). The bias state must absorb it: after 5 time constants (5/400 s) plus margin
  // the velocity error is set only by the 1 ms sampling of a smooth signal.
  KinematicObserver observer(400.0, kEstimatorPeriod_s);
  double worst_velocity = 0.0, worst_bias = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * kEstimatorPeriod_s;
    observer.correct(x(t));
    if (t > 0.1) {
      worst_velocity = std::max(worst_velocity, std::abs(observer.velocity() - v(t)));
      worst_bias = std::max(worst_bias, std::abs(observer.bias() - 10.0));
    }
    observer.predict(a(t) - 10.0);
  }
  // a(t) held over a period differs from the true a by <= |x'''| T = 0.25 mm/s^3 * ... :
  // |x'''| = A w^3 = 5 m/s^3, so the held-input error is <= 5e-3 m/s^2 and its effect on v
  // below 1e-4 m/s; 1 mm/s leaves room for the observer's transient tail.
  EXPECT_LT(worst_velocity, 1.0e-3);
  EXPECT_LT(worst_bias, 0.05);
}

TEST(KinematicObserver, NoiseGainIsBounded) {
  // White position noise of 30 um (the rig's sensor) and pressure-derived acceleration noise
  // of 1.7 m/s^2 (33 kPa per sensor): the velocity estimate's noise must stay below 10 mm/s,
  // i.e. below 0.4 V through the model-based laws' |theta2|/g0 = 37 V s/m.
  KinematicObserver observer(400.0, kEstimatorPeriod_s);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> position_noise(0.0, 3.0e-5), acceleration_noise(0.0, 1.7);
  double sum_squares = 0.0;
  int n = 0;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * kEstimatorPeriod_s;
    observer.correct(x(t) + position_noise(rng));
    if (t > 0.2) {
      const double e = observer.velocity() - v(t);
      sum_squares += e * e;
      ++n;
    }
    observer.predict(a(t) + acceleration_noise(rng));
  }
  EXPECT_LT(std::sqrt(sum_squares / n), 0.01);
}

TEST(StateEstimator, ForceBalanceIsExactForAConsistentMotion) {
  // Pressures built from the nominal force balance: A p_L = m a + B v.
  model::PlantParameters p;
  StateEstimator estimator(StateAcquisition::kObserver, 10.0, 400.0, p, kEstimatorPeriod_s);
  const double area = p.cylinder.piston_area_m2;
  const double load_pressure = (p.load.mass_kg * 3.0 + p.load.viscous_damping_N_s_per_m * 0.1) / area;
  EXPECT_NEAR(estimator.force_balance_acceleration(0.0, 0.1, load_pressure), 3.0, 1e-12);
}

TEST(StateEstimator, EveryRigModeRecoversVelocityAndAccelerationFromPositionAndPressures) {
  model::PlantParameters p;
  const double area = p.cylinder.piston_area_m2;
  for (StateAcquisition mode : {StateAcquisition::kDifferentiator,
                                StateAcquisition::kAidedDifferentiator,
                                StateAcquisition::kObserver}) {
    StateEstimator estimator(mode, 2.0, 400.0, p, kEstimatorPeriod_s);
    double worst_v = 0.0, worst_a = 0.0;
    for (int k = 0; k <= 3000; ++k) {
      const double t = k * kEstimatorPeriod_s;
      Measurement m;
      m.position_m = x(t);
      const double load_pressure =
          (p.load.mass_kg * a(t) + p.load.viscous_damping_N_s_per_m * v(t)) / area;
      m.pressure1_Pa = 7.5e6 + 0.5 * load_pressure;
      m.pressure2_Pa = 7.5e6 - 0.5 * load_pressure;
      const StateEstimate estimate = estimator.update(m);
      if (t > 0.5) {
        worst_v = std::max(worst_v, std::abs(estimate.velocity_m_per_s - v(t)));
        worst_a = std::max(worst_a, std::abs(estimate.acceleration_m_per_s2 - a(t)));
      }
    }
    // Velocity within the differentiator's 3 kicks (6.6 mm/s); the acceleration error is the
    // velocity error times B/m = 56.5 1/s.
    EXPECT_LT(worst_v, 6.6e-3) << kStateAcquisitionNames[static_cast<int>(mode)];
    EXPECT_LT(worst_a, 56.52 * 6.6e-3 + 1e-6) << kStateAcquisitionNames[static_cast<int>(mode)];
  }
}

TEST(StateEstimator, IdealModePassesTheTruthFields) {
  StateEstimator estimator(StateAcquisition::kIdeal, 1.0, 1.0, model::PlantParameters{}, kEstimatorPeriod_s);
  Measurement m;
  m.position_m = 0.01;
  m.true_velocity_m_per_s = 0.2;
  m.true_acceleration_m_per_s2 = -3.0;
  const StateEstimate e = estimator.update(m);
  EXPECT_EQ(e.velocity_m_per_s, 0.2);
  EXPECT_EQ(e.acceleration_m_per_s2, -3.0);
}

}  // namespace
}  // namespace hydrosteer::control
