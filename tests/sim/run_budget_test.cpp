// Issue 9: what a run takes follows from its settings, with arithmetic that cannot overflow.
#include "hydrosteer/sim/run_budget.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string_view>

#include <gtest/gtest.h>

#include "hydrosteer/sim/scan_grid.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::sim {
namespace {

constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;

TEST(RunBudget, CountsRowsBytesAndSubStepsOfTheNominalRun) {
  const SimulationSettings settings;  // 6 s at 1 kHz, N = 2, adaptive up to 64
  const RunBudget b = run_budget(settings, 1, 2.0 * kGiB);
  EXPECT_TRUE(b.fits());
  EXPECT_EQ(b.periods, 6000.0);
  EXPECT_EQ(b.trace_rows, 6001.0);
  EXPECT_EQ(b.trace_columns, kTraceFixedColumns.size() + 1);
  EXPECT_EQ(b.trace_bytes, 6001.0 * 23.0 * 8.0);
  EXPECT_EQ(b.plant_substeps_min, 12000.0);
  EXPECT_EQ(b.plant_substeps_max, 6000.0 * 64.0);
  // The recorder allocates exactly what the budget counted.
  const std::array<std::string_view, 1> signal{"error_m"};
  const TraceRecorder trace(static_cast<std::int64_t>(b.trace_rows), signal);
  EXPECT_EQ(static_cast<double>(trace.capacity() * trace.column_count() * sizeof(double)),
            b.trace_bytes);
}

TEST(RunBudget, TheCombinationThatCrashedIsRefusedNamingTheKey) {
  // 8.02e17 periods: names x capacity wrapped around 2^64 to a 2455-element buffer that the
  // run wrote past (SIGSEGV before issue 9).
  SimulationSettings s;
  s.duration_s = 729444.1739130436;
  s.control_period_s = 9.094947017729282e-13;
  const RunBudget b = run_budget(s, 1, 2.0 * kGiB);
  ASSERT_FALSE(b.fits());
  EXPECT_EQ(b.errors.front().key, "simulation.control_period_s");
  EXPECT_NE(b.errors.front().message.find("more than 2^53"), std::string::npos);
}

TEST(RunBudget, ATraceOverTheMemoryBudgetIsRefusedWithWhatFits) {
  SimulationSettings s;
  s.duration_s = 1.0e6;  // the largest admissible duration: 1e9 rows, 171 GiB
  const RunBudget b = run_budget(s, 1, 2.0 * kGiB);
  ASSERT_FALSE(b.fits());
  EXPECT_EQ(b.errors.front().key, "simulation.duration_s");
  const std::string& m = b.errors.front().message;
  EXPECT_NE(m.find("1000000001 rows x 23 columns = 171 GiB"), std::string::npos) << m;
  EXPECT_NE(m.find("shorten simulation.duration_s to at most 11671.1 s"), std::string::npos) << m;
  EXPECT_NE(m.find("raise simulation.control_period_s to at least 0.0856817 s"), std::string::npos)
      << m;
  // What the message proposes fits.
  s.duration_s = 11671.0;
  EXPECT_TRUE(run_budget(s, 1, 2.0 * kGiB).fits());
}

TEST(RunBudget, EveryExtremeOfTheSettingsGivesFiniteFigures) {
  for (const double duration : {1.0e-9, 1.0, 1.0e6}) {
    for (const double period : {1.0e-300, 1.0e-9, 1.0e-3, 1.0}) {
      for (const int substeps : {1, 10000}) {
        SimulationSettings s;
        s.duration_s = duration;
        s.control_period_s = period;
        s.plant_substeps = substeps;
        s.max_plant_substeps = 10000;
        const RunBudget b = run_budget(s, 64, 2.0 * kGiB);
        EXPECT_TRUE(std::isfinite(b.trace_bytes) && std::isfinite(b.plant_substeps_max));
        EXPECT_TRUE(b.fits() == (b.trace_bytes <= 2.0 * kGiB && b.periods <= kMaxPeriodCount));
      }
    }
  }
}

TEST(TraceRecorder, ASizeThatWouldWrapAroundIsRefusedNotAllocated) {
  const std::array<std::string_view, 1> signal{"error_m"};
  // 23 x 802032351030850177 = 2^64 + 2455: the wrapped size used to be allocated.
  EXPECT_THROW(TraceRecorder(802032351030850177LL, signal), std::invalid_argument);
}

TEST(Simulator, APeriodCountBeyond2To53IsRefusedAtConstruction) {
  SimulationSettings s;
  s.duration_s = 1.0e6;
  s.control_period_s = 1.0e-12;
  EXPECT_THROW(Simulator(model::Plant(model::PlantParameters{}), SineReference{}, Disturbance{},
                         SensorParameters{}, ActuatorParameters{}, s),
               std::invalid_argument);
}

TEST(ScanGrid, ALongHorizonIsScannedInBoundedWorkAndSaysSo) {
  const ScanGrid fine = make_scan_grid(0.0, 6.0, 1.0e-4);
  EXPECT_EQ(fine.intervals, 60000);
  EXPECT_FALSE(fine.coarsened);
  EXPECT_EQ(fine.time(fine.intervals), 6.0);
  const ScanGrid longest = make_scan_grid(0.0, 1.0e6, 1.0e-4);
  EXPECT_EQ(longest.intervals, kMaxScanIntervals);
  EXPECT_TRUE(longest.coarsened);
  EXPECT_DOUBLE_EQ(longest.step_s, 0.1);
  EXPECT_EQ(longest.time(longest.intervals), 1.0e6);
}

}  // namespace
}  // namespace hydrosteer::sim
