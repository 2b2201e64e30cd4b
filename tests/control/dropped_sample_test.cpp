// A bad sample (NaN, out of range) in the middle of a closed-loop run on the simulated rig
// (built-in plant, rig sensors with their seeded noise, 1 kHz, the nominal 20 mm 1 Hz sine):
// the controller holds its last command, its estimators predict through the period instead of
// skipping it, and the drop is counted (control/types.hpp, docs/controllers.md "The
// contract"). Each run is compared with its undisturbed twin (same seeds, so the two are
// bit-identical up to the drop).
//
// Before this contract the controllers commanded 0 V and left their estimators untouched,
// i.e. the observer and the differentiators skipped a period: at the 126 mm/s of the sine's
// zero crossing the kinematic observer then sees an innovation of about v T = 0.13 mm, which
// its gain l2 = 3 q^2 (2 - q) / (2 T) = 273 1/s (omega = 400 rad/s) turns into a velocity
// error of some 30 mm/s on the next sample. The wrapper below emulates that old contract on
// the same run, and the tests check that it does fail the bounds (23-36 mm/s measured against
// the 5 mm/s bound).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "closed_loop_support.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kDropTick = 1500;  // t = 1.5 s: the sine's zero crossing, |v| maximal

/// Forwards to a controller, corrupting the measurement of ticks [first, first + count).
template <class C>
struct Corrupting {
  static constexpr auto kSignalNames = C::kSignalNames;
  C inner;
  std::int64_t first = -1;
  int count = 0;
  void (*corrupt)(Measurement&) = nullptr;
  /// Emulates the contract before this one on the corrupted ticks: 0 V and the controller not
  /// updated at all (its estimators skip the period).
  bool legacy = false;
  std::int64_t tick = 0;

  void reset() noexcept {
    inner.reset();
    tick = 0;
  }
  [[nodiscard]] double control_period_s() const noexcept { return inner.control_period_s(); }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return inner.dropped_samples(); }
  [[nodiscard]] auto signals() const noexcept { return inner.signals(); }
  [[nodiscard]] Command update(const Measurement& m, const ReferenceSample& r) noexcept {
    Measurement seen = m;
    const bool hit = corrupt != nullptr && tick >= first && tick < first + count;
    ++tick;
    if (hit && legacy) return Command{0.0, Fault::kNonFiniteMeasurement, false};
    if (hit) corrupt(seen);
    return inner.update(seen, r);
  }
};

struct Tick {
  Command command;
  double velocity_estimate_m_per_s;
  double error_m;
};

struct Run {
  std::vector<Tick> ticks;
  double rms_error_after_1s_m = 0.0;
  std::int64_t dropped = 0;
};

template <class C>
Run run(C controller, std::size_t velocity_signal, int bad_count,
        void (*corrupt)(Measurement&), bool legacy = false) {
  testing::RunOptions options;
  options.duration_s = 2.0;
  sim::Simulator simulator = testing::make_simulator(options);
  Corrupting<C> wrapped{std::move(controller), kDropTick, bad_count, corrupt, legacy};
  struct Recorder {
    std::size_t velocity_signal;
    Run out;
    double sum_squares = 0.0;
    long count = 0;
    void on_tick(const sim::TickRecord& tick, std::span<const double> signals) {
      const double error = tick.reference.position_m - tick.state.position();
      out.ticks.push_back({tick.command, signals[velocity_signal], error});
      if (tick.time_s >= 1.0) {
        sum_squares += error * error;
        ++count;
      }
    }
  } recorder{velocity_signal, {}};
  const sim::RunResult result = simulator.run(wrapped, recorder);
  EXPECT_TRUE(result.ok());
  recorder.out.rms_error_after_1s_m =
      std::sqrt(recorder.sum_squares / static_cast<double>(recorder.count));
  recorder.out.dropped = wrapped.dropped_samples();
  return recorder.out;
}

struct Corruption {
  const char* what;
  int count;
  void (*corrupt)(Measurement&);
  Fault expected;
};

const Corruption kCorruptions[] = {
    {"one NaN position", 1, [](Measurement& m) { m.position_m = kNaN; },
     Fault::kNonFiniteMeasurement},
    {"one p1 of 200 MPa", 1, [](Measurement& m) { m.pressure1_Pa = 2.0e8; },
     Fault::kOutOfRangeMeasurement},
    {"three NaN positions", 3, [](Measurement& m) { m.position_m = kNaN; },
     Fault::kNonFiniteMeasurement},
};

/// The claims of the contract, for one controller and each corruption.
template <class C>
void expect_predicted_through(const C& prototype, std::size_t velocity_signal,
                              double max_velocity_gap_m_per_s, double max_rms_ratio,
                              double min_legacy_gap_m_per_s) {
  const Run twin = run(prototype, velocity_signal, 0, nullptr);
  ASSERT_EQ(twin.dropped, 0);
  for (const Corruption& c : kCorruptions) {
    SCOPED_TRACE(c.what);
    const Run hit = run(prototype, velocity_signal, c.count, c.corrupt);
    ASSERT_EQ(hit.ticks.size(), twin.ticks.size());
    const auto k0 = static_cast<std::size_t>(kDropTick);
    // Identical up to the drop (the twin's seeds).
    EXPECT_EQ(hit.ticks[k0 - 1].command.voltage_V, twin.ticks[k0 - 1].command.voltage_V);
    const double before = hit.ticks[k0 - 1].command.voltage_V;
    ASSERT_NE(before, 0.0);  // else "held" and "nulled" could not be told apart
    for (int i = 0; i < c.count; ++i) {
      const Command& during = hit.ticks[k0 + static_cast<std::size_t>(i)].command;
      EXPECT_EQ(during.voltage_V, before) << "bad sample " << i << ": the command is held";
      EXPECT_EQ(during.fault, c.expected);
    }
    const Tick& after = hit.ticks[k0 + static_cast<std::size_t>(c.count)];
    EXPECT_EQ(after.command.fault, Fault::kNone);
    EXPECT_EQ(hit.dropped, static_cast<std::int64_t>(c.count));
    // The estimate right after the drop is the undisturbed one's, to within what the held
    // command changed in the plant (the estimator did not skip a period).
    const double gap = std::abs(after.velocity_estimate_m_per_s -
                                twin.ticks[k0 + static_cast<std::size_t>(c.count)]
                                    .velocity_estimate_m_per_s);
    EXPECT_LT(gap, max_velocity_gap_m_per_s);
    EXPECT_LT(hit.rms_error_after_1s_m, max_rms_ratio * twin.rms_error_after_1s_m);
    // The contract before this one (0 V, the estimators skip the period), emulated by the
    // wrapper on the same run: what this test would have seen.
    if (min_legacy_gap_m_per_s > 0.0) {
      const Run legacy = run(prototype, velocity_signal, c.count, c.corrupt, true);
      const std::size_t k = k0 + static_cast<std::size_t>(c.count);
      EXPECT_EQ(legacy.ticks[k0].command.voltage_V, 0.0);
      EXPECT_GT(std::abs(legacy.ticks[k].velocity_estimate_m_per_s -
                         twin.ticks[k].velocity_estimate_m_per_s),
                min_legacy_gap_m_per_s);
    }
  }
}

// Measured at this drop (velocity gap on the first good sample after it, new / emulated old
// contract; RMS error after 1 s relative to the twin, new / old, for 1 and 3 NaN samples):
//   PID       8.5 / 46.5 mm/s (3 NaN: 11.4 / 49.0); RMS +0.0 / +0.3 % (3 NaN: -0.0 / +1.5 %)
//   ABC       0.5 / 26.3 mm/s (3 NaN:  0.1 / 27.6); RMS +0.6 / +1.8 % (3 NaN: +0.8 / +19 %)
//   ABSMC-DO  0.5 / 28.5 mm/s (3 NaN:  3.1 / 35.7); RMS -3.6 / -0.9 % (3 NaN: +3.0 / +22 %)
// (PID's gap is its filtered velocity's noise: T_f = 2 ms on 30 um position noise.)
TEST(DroppedSample, PidHoldsItsCommandAndIntegratorAndPredictsItsDerivativeFilter) {
  expect_predicted_through(Pid(PidGains{}, 1.0e-3), 4, 0.015, 1.02, 0.03);
}

TEST(DroppedSample, AbcHoldsItsCommandAndItsObserverPredictsThrough) {
  static_assert(Abc::kSignalNames[7] == "velocity_estimate_m_per_s");
  expect_predicted_through(Abc(AbcGains{}, model::PlantParameters{}, 1.0e-3), 7, 0.005, 1.05,
                           0.02);
}

TEST(DroppedSample, AbsmcDoHoldsItsCommandAndItsObserversPredictThrough) {
  static_assert(AbsmcDo::kSignalNames[6] == "velocity_estimate_m_per_s");
  expect_predicted_through(AbsmcDo(AbsmcDoGains{}, model::PlantParameters{}, 1.0e-3), 6,
                           0.005, 1.05, 0.02);
}

TEST(DroppedSample, TheDifferentiatorsHoldAndCountToo) {
  for (const StateAcquisition mode :
       {StateAcquisition::kDifferentiator, StateAcquisition::kAidedDifferentiator}) {
    SCOPED_TRACE(kStateAcquisitionNames[static_cast<std::size_t>(mode)]);
    AbsmcDoGains gains;
    gains.state_acquisition = mode;
    // The sampled sliding-mode differentiator chatters by about lambda0 L T = 11 mm/s, as much
    // as a skipped period costs it here (measured gaps 11-22 mm/s either way), so the velocity
    // bound only says the prediction does no harm; hold, count and RMS (+6 % at most) are the
    // claims.
    expect_predicted_through(AbsmcDo(gains, model::PlantParameters{}, 1.0e-3), 6, 0.03, 1.10,
                             0.0);
  }
}

TEST(DroppedSample, ProportionalHoldsItsCommandAndDroppingAllocatesNothing) {
  Proportional controller({}, 1.0e-3);
  Measurement m;
  m.position_m = 0.0;
  m.pressure1_Pa = m.pressure2_Pa = 7.5e6;
  const ReferenceSample r{0.01, 0.0, 0.0, 0.0};
  const Command good = controller.update(m, r);
  ASSERT_EQ(good.voltage_V, 4.0);
  Measurement bad = m;
  bad.position_m = kNaN;
  hydrosteer::testing::AllocationScope scope;
  const Command held = controller.update(bad, r);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(held.voltage_V, 4.0);
  EXPECT_EQ(held.fault, Fault::kNonFiniteMeasurement);
  EXPECT_EQ(controller.dropped_samples(), 1);
  controller.reset();
  EXPECT_EQ(controller.dropped_samples(), 0);
  EXPECT_EQ(controller.update(bad, r).voltage_V, 0.0);  // nothing to hold after a reset
}

}  // namespace
}  // namespace hydrosteer::control
