// The HIL link end to end on 127.0.0.1: a PlantServer in a thread (bounded: every test stops it),
// the HilBackend as the controller side.
#include "hydrosteer/rt/hil_backend.hpp"

#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "../io/io_test_support.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/scenario_runner.hpp"
#include "hydrosteer/rt/plant_server.hpp"
#include "hydrosteer/sim/trace.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

/// The paper's nominal scenario (4.2.1) with ABSMC-DO, shortened to `duration_s` (> 0).
sim::Scenario nominal_scenario(double duration_s = 0.0) {
  sim::Scenario s = io::load_scenario(hydrosteer::testing::source_dir() / "scenarios" /
                                      "paper_4_2_1_no_disturbance.toml");
  if (duration_s > 0.0) s.simulation.duration_s = duration_s;
  return s;
}

sim::Simulator make_plant(const sim::Scenario& s) {
  const double horizon = s.simulation.duration_s;
  return analysis::make_simulator(analysis::Experiment{
      s, s.plant, io::build_reference(s.reference, horizon),
      io::build_disturbance(s.disturbance, horizon)});
}

/// A plant server serving on 127.0.0.1:<free port> in a thread until the fixture ends.
class ServedPlant {
 public:
  ServedPlant(const sim::Scenario& scenario, const PreSharedKey& key, LinkFaultSpec faults = {})
      : simulator_(make_plant(scenario)),
        server_(simulator_, key, PlantServerOptions{parse_endpoint("127.0.0.1:0"), 1.0, 0, faults}),
        thread_([this] { server_.serve(stop_); }) {}
  ~ServedPlant() { stop(); }
  [[nodiscard]] UdpEndpoint endpoint() const { return server_.local_endpoint(); }
  /// Read only after the thread stopped (stop()).
  [[nodiscard]] const PlantServer& server() const { return server_; }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  sim::Simulator simulator_;
  PlantServer server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

HilBackendOptions options_for(const sim::Scenario& s, const UdpEndpoint& plant, HilMode mode) {
  HilBackendOptions o;
  o.plant = plant;
  o.mode = mode;
  o.control_period_s = s.simulation.control_period_s;
  o.period_count = std::llround(s.simulation.duration_s / s.simulation.control_period_s);
  return o;
}

control::AbsmcDo make_controller(const sim::Scenario& s) {
  return control::AbsmcDo(std::get<control::AbsmcDoGains>(s.controller), s.plant,
                          s.simulation.control_period_s);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Hil, LockstepRunReproducesTheOfflineSimulationBitForBit) {
  const sim::Scenario scenario = nominal_scenario();  // the whole 6 s run
  // Offline: exactly what `hydrosteer simulate` runs.
  sim::Simulator offline = make_plant(scenario);
  auto offline_controller = make_controller(scenario);
  auto trace = sim::TraceRecorder::for_run<control::AbsmcDo>(offline);
  ASSERT_TRUE(offline.run(offline_controller, trace).ok());

  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  HilBackend hil(key, options_for(scenario, plant.endpoint(), HilMode::kLockstep));
  auto controller = make_controller(scenario);
  controller.reset();
  const sim::Reference& reference = offline.reference();
  const std::int64_t periods = offline.period_count();
  ASSERT_EQ(trace.rows(), static_cast<std::size_t>(periods + 1));
  std::vector<double> commands;
  for (std::int64_t k = 0; k <= periods; ++k) {
    const ReadResult r = hil.read(k);
    ASSERT_EQ(r.flags, kHardwareOk) << "tick " << k;
    ASSERT_EQ(hil.last_measurement().tick, k);
    const double t = static_cast<double>(k) * scenario.simulation.control_period_s;
    const control::Command c = controller.update(r.measurement, sim::evaluate(reference, t));
    commands.push_back(c.voltage_V);
    ASSERT_EQ(hil.write(k, c.voltage_V).flags, kHardwareOk);
    // The plant's truth, as the trace recorded it.
    const auto& m = hil.last_measurement();
    ASSERT_TRUE(same_bits(m.true_state[0], trace.column("position_m")[k])) << k;
    ASSERT_TRUE(same_bits(m.true_state[2], trace.column("pressure1_Pa")[k])) << k;
    ASSERT_TRUE(same_bits(m.true_state[4], trace.column("spool_position_m")[k])) << k;
    ASSERT_TRUE(same_bits(m.position_m, trace.column("measured_position_m")[k])) << k;
    ASSERT_TRUE(same_bits(m.pressure2_Pa, trace.column("measured_pressure2_Pa")[k])) << k;
    ASSERT_TRUE(same_bits(m.external_force_N, trace.column("external_force_N")[k])) << k;
  }
  hil.close();
  for (std::int64_t k = 0; k <= periods; ++k) {
    ASSERT_TRUE(same_bits(commands[static_cast<std::size_t>(k)], trace.column("command_V")[k])) << k;
    ASSERT_TRUE(same_bits(hil.applied_voltage(k), trace.column("applied_voltage_V")[k])) << k;
  }
  EXPECT_TRUE(hil.plant_run_complete());
  EXPECT_EQ(hil.link_counters().rejected_total(), 0u);
  plant.stop();
  EXPECT_EQ(plant.server().stats().commands_applied, static_cast<std::uint64_t>(periods + 1));
  EXPECT_EQ(plant.server().stats().periods_without_command, 0u);
  EXPECT_EQ(plant.server().link_counters().rejected_total(), 0u);
}

TEST(Hil, ReadAndWriteAllocateNothing) {
  const sim::Scenario scenario = nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  HilBackend hil(key, options_for(scenario, plant.endpoint(), HilMode::kLockstep));
  hydrosteer::testing::AllocationScope scope;
  for (std::int64_t k = 0; k < 100; ++k) {
    (void)hil.read(k);
    (void)hil.write(k, 0.1);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(Hil, NoPlantServerGivesAClearErrorWithinTheConnectTimeout) {
  const sim::Scenario scenario = nominal_scenario(0.2);
  // A bound socket nobody answers on.
  UdpSocket silent = UdpSocket::bind(parse_endpoint("127.0.0.1:0"));
  HilBackendOptions o = options_for(scenario, silent.local_endpoint(), HilMode::kFree);
  o.connect_timeout_s = 0.3;
  try {
    HilBackend hil(generate_key(), o);
    ADD_FAILURE() << "connected to nobody";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no plant-server answered"), std::string::npos);
  }
}

TEST(Hil, AControllerWithAnotherKeyIsNeverServed) {
  const sim::Scenario scenario = nominal_scenario(0.2);
  ServedPlant plant(scenario, generate_key());
  HilBackendOptions o = options_for(scenario, plant.endpoint(), HilMode::kLockstep);
  o.connect_timeout_s = 0.3;
  EXPECT_THROW(HilBackend(generate_key(), o), std::runtime_error);
  plant.stop();
  EXPECT_EQ(plant.server().stats().sessions, 0u);
  EXPECT_GE(plant.server().link_counters().rejected_for(RejectReason::kAuthenticationFailed), 1u);
}

TEST(Hil, AHelloWithAnotherControlPeriodIsRefused) {
  const sim::Scenario scenario = nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  HilBackendOptions o = options_for(scenario, plant.endpoint(), HilMode::kLockstep);
  o.control_period_s = 2e-3;
  o.connect_timeout_s = 0.3;
  EXPECT_THROW(HilBackend(key, o), std::runtime_error);
  plant.stop();
  EXPECT_GE(plant.server().stats().hellos_refused, 1u);
}

}  // namespace
}  // namespace hydrosteer::rt
