// Contract tests common to every controller: safe output on bad measurements, never NaN, zero
// heap allocations in update(), and configure-time validation.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "hydrosteer/analysis/realistic_comparison.hpp"
#include "hydrosteer/control/any_controller.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPeriod = 1.0e-3;

AnyController make(const ControllerConfig& config) {
  return make_controller(config, model::PlantParameters{}, kPeriod);
}

/// The laws with the shared measurement predictor switched on (sensor age 1, actuator 1.5 ms,
/// the 150 rad/s spool): the same contract holds with it.
template <class G>
G predicted() {
  G g;
  g.predictor_sample_age_periods = 1;
  g.predictor_latency_s = 1.5e-3;
  g.predictor_spool_bandwidth_rad_per_s = 150.0;
  return g;
}

/// ARC-LESO as the realistic protocol runs it (analysis::realistic_controllers: the
/// pressure-read parts, split poles and the acquisition phase, its observer gains recomputed
/// every period while it narrows).
ControllerConfig arc_leso_of_the_realistic_protocol() {
  for (const analysis::RealisticController& c : analysis::realistic_controllers()) {
    if (c.label == "ARC-LESO") return c.start;
  }
  throw std::logic_error("analysis::realistic_controllers() has no ARC-LESO");
}

const ControllerConfig kConfigs[] = {ProportionalGains{},
                                     PidGains{},
                                     AbcGains{},
                                     AbsmcDoGains{},
                                     ArcLesoGains{},
                                     predicted<PidGains>(),
                                     predicted<AbcGains>(),
                                     predicted<AbsmcDoGains>(),
                                     arc_leso_of_the_realistic_protocol()};

Measurement good_measurement(double t) {
  Measurement m;
  m.time_s = t;
  m.position_m = 0.01 * std::sin(6.0 * t);
  m.pressure1_Pa = 7.6e6;
  m.pressure2_Pa = 7.4e6;
  m.true_velocity_m_per_s = 0.06 * std::cos(6.0 * t);
  m.true_acceleration_m_per_s2 = -0.36 * std::sin(6.0 * t);
  return m;
}

ReferenceSample reference(double t) {
  return {0.02 * std::sin(6.0 * t), 0.12 * std::cos(6.0 * t), -0.72 * std::sin(6.0 * t),
          -4.32 * std::cos(6.0 * t)};
}

Command step(AnyController& c, const Measurement& m, const ReferenceSample& r) {
  return std::visit([&](auto& x) noexcept { return x.update(m, r); }, c);
}

class EveryController : public ::testing::TestWithParam<int> {};

TEST_P(EveryController, BadMeasurementsHoldTheLastCommandCountAndRaiseTheRightFault) {
  struct Case {
    const char* what;
    void (*corrupt)(Measurement&);
    Fault expected;
  };
  const Case cases[] = {
      {"NaN position", [](Measurement& m) { m.position_m = kNaN; }, Fault::kNonFiniteMeasurement},
      {"inf position", [](Measurement& m) { m.position_m = kInf; }, Fault::kNonFiniteMeasurement},
      {"NaN p1", [](Measurement& m) { m.pressure1_Pa = kNaN; }, Fault::kNonFiniteMeasurement},
      {"-inf p2", [](Measurement& m) { m.pressure2_Pa = -kInf; }, Fault::kNonFiniteMeasurement},
      {"position 2 m", [](Measurement& m) { m.position_m = 2.0; }, Fault::kOutOfRangeMeasurement},
      {"p1 200 MPa", [](Measurement& m) { m.pressure1_Pa = 2.0e8; }, Fault::kOutOfRangeMeasurement},
      {"p2 -1 MPa", [](Measurement& m) { m.pressure2_Pa = -1.0e6; }, Fault::kOutOfRangeMeasurement},
  };
  for (const Case& c : cases) {
    AnyController controller = make(kConfigs[GetParam()]);
    // Run a few good samples first so internal states are non-trivial.
    Command last;
    for (int k = 0; k < 20; ++k) {
      const double t = k * kPeriod;
      last = step(controller, good_measurement(t), reference(t));
    }
    ASSERT_NE(last.voltage_V, 0.0) << c.what;  // else held and nulled look alike
    Measurement bad = good_measurement(0.02);
    c.corrupt(bad);
    last = step(controller, good_measurement(0.019), reference(0.019));
    const Command command = step(controller, bad, reference(0.02));
    EXPECT_EQ(command.voltage_V, last.voltage_V) << c.what;
    EXPECT_EQ(command.fault, c.expected) << c.what;
    std::visit([&](const auto& x) { EXPECT_EQ(x.dropped_samples(), 1) << c.what; }, controller);
    // And it recovers on the next good sample with a finite command and no fault.
    const Command next = step(controller, good_measurement(0.021), reference(0.021));
    EXPECT_EQ(next.fault, Fault::kNone) << c.what;
    EXPECT_TRUE(std::isfinite(next.voltage_V)) << c.what;
  }
}

TEST_P(EveryController, NonFiniteReferenceFaults) {
  AnyController controller = make(kConfigs[GetParam()]);
  ReferenceSample r = reference(0.0);
  r.jerk_m_per_s3 = kNaN;
  const Command command = step(controller, good_measurement(0.0), r);
  EXPECT_EQ(command.voltage_V, 0.0);  // the first sample: no command to hold yet
  EXPECT_EQ(command.fault, Fault::kNonFiniteMeasurement);
}

TEST_P(EveryController, GarbageStreamNeverGivesNonFiniteOrOutOfRangeOutput) {
  AnyController controller = make(kConfigs[GetParam()]);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> position(-0.9, 0.9), pressure(-0.1e6, 59.0e6);
  for (int k = 0; k < 2000; ++k) {
    Measurement m;
    m.position_m = position(rng);
    m.pressure1_Pa = pressure(rng);
    m.pressure2_Pa = pressure(rng);
    m.true_velocity_m_per_s = position(rng) * 100.0;
    m.true_acceleration_m_per_s2 = position(rng) * 1.0e4;
    const Command command = step(controller, m, reference(k * kPeriod));
    ASSERT_TRUE(std::isfinite(command.voltage_V));
    ASSERT_LE(std::abs(command.voltage_V), 10.0);
  }
}

TEST_P(EveryController, TenThousandUpdatesAllocateNothing) {
  AnyController controller = make(kConfigs[GetParam()]);
  double checksum = 0.0;
  std::size_t allocations = 0;
  {
    hydrosteer::testing::AllocationScope scope;
    for (int k = 0; k < 10000; ++k) {
      const double t = k * kPeriod;
      checksum += step(controller, good_measurement(t), reference(t)).voltage_V;
      std::visit([&](auto& c) noexcept { checksum += c.signals()[0]; }, controller);
    }
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0U);
  EXPECT_TRUE(std::isfinite(checksum));
}

std::string controller_name(const ::testing::TestParamInfo<int>& param) {
  static const char* const kNames[] = {
      "Proportional",    "Pid",          "Abc",          "AbsmcDo",
      "ArcLeso",         "PidPredicted", "AbcPredicted", "AbsmcDoPredicted",
      "ArcLesoAcquiring"};
  return kNames[param.param];
}

INSTANTIATE_TEST_SUITE_P(Controllers, EveryController,
                         ::testing::Range(0, static_cast<int>(std::size(kConfigs))),
                         controller_name);

TEST(ControllerConstruction, InvalidGainsNameTheFieldAndTheRange) {
  AbsmcDoGains bad;
  bad.k1_per_s = -1.0;
  try {
    (void)make(bad);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("absmc-do"), std::string::npos) << what;
    EXPECT_NE(what.find("k1_per_s"), std::string::npos) << what;
    EXPECT_NE(what.find("must lie in (0, inf"), std::string::npos) << what;
  }
  PidGains pid;
  pid.derivative_filter_time_constant_s = kNaN;
  EXPECT_THROW((void)make(pid), std::invalid_argument);
  AbcGains abc;
  abc.min_input_gain_ratio = 1.5;  // the nominal b = 1 must lie in the box
  EXPECT_THROW((void)make(abc), std::invalid_argument);
  AbsmcDoGains substeps;
  substeps.observer_substeps = 0;
  EXPECT_THROW((void)make(substeps), std::invalid_argument);
}

TEST(ControllerConstruction, IdealAcquisitionWithoutTruthFieldsFaultsInsteadOfNaN) {
  AbsmcDoGains gains;
  gains.state_acquisition = StateAcquisition::kIdeal;
  AnyController controller = make(gains);
  Measurement rig = good_measurement(0.0);
  rig.true_velocity_m_per_s = kNaN;  // as on the rig
  const Command command = step(controller, rig, reference(0.0));
  EXPECT_EQ(command.voltage_V, 0.0);
  EXPECT_EQ(command.fault, Fault::kNonFiniteMeasurement);
}

TEST(AnyControllerTest, ReportsTypeAndSignalNames) {
  EXPECT_EQ(type_name(make(AbsmcDoGains{})), "absmc-do");
  EXPECT_EQ(type_name(make(AbcGains{})), "abc");
  EXPECT_EQ(type_name(make(PidGains{})), "pid");
  EXPECT_EQ(signal_names(make(AbsmcDoGains{})).size(), AbsmcDo::kSignalNames.size());
  EXPECT_EQ(signal_names(make(AbsmcDoGains{}))[5], "z2_m_per_s3");
}

// The controller types are the alternatives of ControllerConfig, named by their gains'
// kTypeName: the list, the name of a config and the name of the controller built from it agree
// for every law, arc-leso included.
TEST(ControllerTypes, OneListNamesEveryConfigAndItsController) {
  constexpr auto names = controller_type_names();
  static_assert(names.size() == std::variant_size_v<ControllerConfig>);
  EXPECT_EQ(std::vector<std::string_view>(names.begin(), names.end()),
            (std::vector<std::string_view>{"proportional", "pid", "abc", "absmc-do", "arc-leso"}));
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    const auto one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
      using Gains = std::variant_alternative_t<K, ControllerConfig>;
      const ControllerConfig config{std::in_place_index<K>};
      EXPECT_EQ(type_name(config), Gains::kTypeName);
      EXPECT_EQ(names[K], Gains::kTypeName);
      EXPECT_EQ(type_name(make(Gains{})), Gains::kTypeName);
    };
    (one(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<names.size()>{});
}

}  // namespace
}  // namespace hydrosteer::control
