// TraceRecorder: preallocated column storage, one row per control instant, no allocation.
#include "hydrosteer/sim/trace.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/plant.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::sim {
namespace {

constexpr std::array<std::string_view, 2> kSignals{"alpha_m", "beta_V"};

TEST(TraceRecorder, RecordingSixThousandTicksAllocatesNothing) {
  TraceRecorder trace(6001, kSignals);
  model::PlantState state;
  state.position() = 0.01;
  state.pressure1() = 8.0e6;
  state.pressure2() = 7.0e6;
  const control::ReferenceSample reference{0.02, 0.1, 0.3, 0.4};
  const control::Measurement measurement{0.0, 0.011, 8.1e6, 6.9e6};
  const std::array<double, 2> signals{1.5, -2.5};
  std::size_t allocations = 0;
  {
    testing::AllocationScope scope;
    for (std::int64_t k = 0; k < 6000; ++k) {
      const control::Command command{0.001 * static_cast<double>(k), control::Fault::kNone,
                                     k % 2 == 0};
      trace.on_tick(TickRecord{k, 1e-3 * static_cast<double>(k), state, 2.0, reference,
                               measurement, command, 0.5, ForceSample{100.0, 10.0}},
                    signals);
    }
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  ASSERT_EQ(trace.rows(), 6000u);
  EXPECT_EQ(trace.column("time_s")[5999], 1e-3 * 5999.0);
  EXPECT_EQ(trace.column("load_pressure_Pa")[17], 1.0e6);
  EXPECT_EQ(trace.column("command_V")[1234], 1.234);
  EXPECT_EQ(trace.column("saturated")[2], 1.0);
  EXPECT_EQ(trace.column("saturated")[3], 0.0);
  EXPECT_EQ(trace.column("measured_pressure2_Pa")[0], 6.9e6);
  EXPECT_EQ(trace.column("external_force_rate_N_per_s")[9], 10.0);
  EXPECT_EQ(trace.column("controller_beta_V")[42], -2.5);
}

TEST(TraceRecorder, DropsRowsBeyondCapacityInsteadOfGrowing) {
  TraceRecorder trace(2, kSignals);
  const model::PlantState state;
  const control::ReferenceSample reference;
  const control::Measurement measurement;
  const control::Command command;
  for (std::int64_t k = 0; k < 5; ++k) {
    trace.on_tick(TickRecord{k, 0.0, state, 0.0, reference, measurement, command, 0.0, {}},
                  std::span<const double>{});  // no signals given: stored as NaN
  }
  EXPECT_EQ(trace.rows(), 2u);
  EXPECT_EQ(trace.dropped_rows(), 3u);
  EXPECT_TRUE(std::isnan(trace.column("controller_alpha_m")[0]));
}

TEST(TraceRecorder, RejectsDuplicateColumnsAndUnknownNames) {
  constexpr std::array<std::string_view, 2> twice{"x", "x"};
  EXPECT_THROW(TraceRecorder(10, twice), std::invalid_argument);
  TraceRecorder trace(10, kSignals);
  EXPECT_THROW((void)trace.column("no_such_column"), std::out_of_range);
  EXPECT_EQ(trace.column_count(), kTraceFixedColumns.size() + 2);
}

TEST(TraceRecorder, RecordsEveryInstantOfARunOnItsTimeGrid) {
  SimulationSettings settings;
  settings.duration_s = 0.05;
  const model::Plant plant(model::PlantParameters{});
  Simulator simulator(plant, SineReference{}, Disturbance{}, SensorParameters{},
                      ActuatorParameters{}, settings);
  control::Proportional controller(control::ProportionalGains{}, simulator.settings().control_period_s);
  auto trace = TraceRecorder::for_run<control::Proportional>(simulator);
  const RunResult result = simulator.run(controller, trace);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(trace.rows(), static_cast<std::size_t>(simulator.period_count() + 1));
  const auto time = trace.column("time_s");
  for (std::size_t k = 0; k < trace.rows(); ++k) {
    EXPECT_EQ(time[k], static_cast<double>(k) * settings.control_period_s);  // k * T_c exactly
  }
  EXPECT_EQ(trace.column("position_m")[trace.rows() - 1], result.final_state.position());
  EXPECT_NE(trace.column("controller_error_m")[trace.rows() - 1], 0.0);
}

}  // namespace
}  // namespace hydrosteer::sim
