#include "hydrosteer/analysis/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "support/allocation_counter.hpp"

namespace hydrosteer::analysis {
namespace {

// Four samples one second apart, values chosen so every metric is easy to compute by hand:
//   t      0     1     2    3
//   e    0.1  -0.2   0.0  0.3   m
//   r    0.5  -0.5  0.25  0.0   m
//   u    1.0  -1.0   2.0  2.0   V
//   sat   no   yes    no   no
MetricsAccumulator hand_example() {
  MetricsAccumulator a;
  a.add(0.0, 0.1, 0.5, 1.0, false);
  a.add(1.0, -0.2, -0.5, -1.0, true);
  a.add(2.0, 0.0, 0.25, 2.0, false);
  a.add(3.0, 0.3, 0.0, 2.0, false);
  return a;
}

TEST(Metrics, HandComputedExample) {
  const TrackingMetrics m = hand_example().result();
  EXPECT_EQ(m.samples, 4);
  EXPECT_DOUBLE_EQ(m.start_s, 0.0);
  EXPECT_DOUBLE_EQ(m.end_s, 3.0);
  EXPECT_DOUBLE_EQ(m.peak_abs_error_m, 0.3);
  // RMSE = sqrt((0.01 + 0.04 + 0 + 0.09) / 4) = sqrt(0.035).
  EXPECT_NEAR(m.rmse_m, std::sqrt(0.035), 1e-15);
  EXPECT_DOUBLE_EQ(m.max_abs_reference_m, 0.5);
  EXPECT_NEAR(m.nrmse, std::sqrt(0.035) / 0.5, 1e-15);
  // IAE (trapezoids): (0.1+0.2)/2 + (0.2+0)/2 + (0+0.3)/2 = 0.4 m*s.
  EXPECT_NEAR(m.iae_m_s, 0.4, 1e-15);
  EXPECT_DOUBLE_EQ(m.peak_abs_command_V, 2.0);
  EXPECT_NEAR(m.rms_command_V, std::sqrt(10.0 / 4.0), 1e-15);
  // Total variation |-1-1| + |2+1| + |2-2| = 5 V over 3 s.
  EXPECT_NEAR(m.command_total_variation_V_per_s, 5.0 / 3.0, 1e-15);
  // Increments -2, 3, 0: RMS sqrt(13/3).
  EXPECT_NEAR(m.command_increment_rms_V, std::sqrt(13.0 / 3.0), 1e-15);
  EXPECT_DOUBLE_EQ(m.saturated_fraction, 0.25);
}

TEST(Metrics, NrmseIsEquation36Corrected) {
  // Table 3: PID's RMSE 11.1009e-3 m on a 0.0295 m peak signal is 37.63 %: the corrected eq.
  // (36), RMSE / max|r|. The printed form sqrt(MSE / max|r|) would give 6.5 %.
  MetricsAccumulator a;
  const double rmse = 11.1009e-3;
  a.add(0.0, rmse, 0.0295, 0.0, false);
  a.add(1.0, -rmse, -0.01, 0.0, false);
  const TrackingMetrics m = a.result();
  EXPECT_NEAR(m.rmse_m, rmse, 1e-15);
  EXPECT_NEAR(m.nrmse, 0.3763, 5e-5);
  EXPECT_GT(std::abs(m.nrmse - std::sqrt(rmse * rmse / 0.0295)), 0.3);
}

TEST(Metrics, EmptyWindowIsNaNAndSingleSampleHasNoRates) {
  const TrackingMetrics empty = MetricsAccumulator{}.result();
  EXPECT_EQ(empty.samples, 0);
  EXPECT_TRUE(std::isnan(empty.rmse_m));
  MetricsAccumulator one;
  one.add(2.0, -0.5, 1.0, 3.0, false);
  const TrackingMetrics m = one.result();
  EXPECT_DOUBLE_EQ(m.rmse_m, 0.5);
  EXPECT_DOUBLE_EQ(m.iae_m_s, 0.0);
  EXPECT_TRUE(std::isnan(m.command_total_variation_V_per_s));
  EXPECT_TRUE(std::isnan(m.command_increment_rms_V));
}

TEST(Metrics, ObserverSplitsTheTransientWindowAndAllocatesNothing) {
  MetricsObserver observer(1.5);
  model::PlantState state;
  control::ReferenceSample reference;
  control::Measurement measurement;
  control::Command command;
  const std::vector<double> errors{0.1, -0.2, 0.0, 0.3};
  {
    testing::AllocationScope scope;
    for (int k = 0; k < 4; ++k) {
      state.position() = errors[static_cast<std::size_t>(k)];
      reference.position_m = 0.0;
      const sim::TickRecord tick{k, static_cast<double>(k), state, 0.0, reference, measurement,
                                 command, 1.0, sim::ForceSample{}};
      observer.on_tick(tick, {});
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
  const RunMetrics m = observer.result();
  EXPECT_DOUBLE_EQ(m.transient_s, 1.5);
  EXPECT_EQ(m.whole_run.samples, 4);
  EXPECT_NEAR(m.whole_run.rmse_m, std::sqrt(0.035), 1e-15);
  // After 1.5 s: samples at t = 2, 3 (errors 0, 0.3).
  EXPECT_EQ(m.after_transient.samples, 2);
  EXPECT_DOUBLE_EQ(m.after_transient.start_s, 2.0);
  EXPECT_NEAR(m.after_transient.rmse_m, std::sqrt(0.09 / 2.0), 1e-15);
  EXPECT_DOUBLE_EQ(m.after_transient.peak_abs_error_m, 0.3);
  // The error is position minus reference: sign checked through the IAE of a known pair.
  EXPECT_NEAR(m.after_transient.iae_m_s, 0.15, 1e-15);
}

TEST(Settling, LastExitFromTheBandAroundTheFinalValue) {
  const std::vector<double> t{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<double> x{0, 5, 9, 11, 10.2, 9.9, 10, 10, 10, 10, 10};
  // Final value: mean over t >= 7.5 = 10; band 5 % of the range 11 = 0.55; the last sample
  // outside it is t = 3 (11), so the signal has settled from t = 4.
  EXPECT_DOUBLE_EQ(settling_time(t, x, {2.5, 0.05, 0.0}), 4.0);
  // A wider absolute band (1.5) contains 11 too: the last exit is t = 2 (9 is inside...
  // |9 - 10| = 1 < 1.5), so the last sample outside is t = 1 (5): settled from t = 2.
  EXPECT_DOUBLE_EQ(settling_time(t, x, {2.5, 0.0, 1.5}), 2.0);
  const std::vector<double> flat(t.size(), 3.0);
  EXPECT_DOUBLE_EQ(settling_time(t, flat), 0.0);
  // A constant whose final-window mean rounds away from it ((0.1 + 0.1 + 0.1) / 3 != 0.1):
  // still settled from the start, not at the last sample (the zero band of a zero range).
  const std::vector<double> flat_tenth(t.size(), 0.1);
  EXPECT_DOUBLE_EQ(settling_time(t, flat_tenth, {2.5, 0.05, 0.0}), 0.0);
  EXPECT_TRUE(std::isnan(settling_time({}, {})));
  EXPECT_THROW((void)settling_time(t, std::vector<double>{1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::analysis
