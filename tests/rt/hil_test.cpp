// The HIL link end to end on 127.0.0.1: a PlantServer in a thread (bounded: every test stops it),
// the HilBackend as the controller side.
#include "hil_support.hpp"

namespace hydrosteer::rt {
namespace {

using namespace hydrosteer::rt::testing;

TEST(Hil, LockstepRunReproducesTheOfflineSimulationBitForBit) {
  const sim::Scenario scenario = paper_nominal_scenario();  // the whole 6 s run
  // Offline: exactly what `hydrosteer simulate` runs.
  sim::Simulator offline = make_plant(scenario);
  auto offline_controller = make_controller(scenario);
  auto trace = sim::TraceRecorder::for_run<control::AbsmcDo>(offline);
  ASSERT_TRUE(offline.run(offline_controller, trace).ok());

  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  HilBackendOptions o = options_for(scenario, plant.endpoint(), HilMode::kLockstep);
  o.reply_window_periods = 1000.0;  // bit for bit needs every answer: wait up to 1 s for one
  HilBackend hil(key, o);
  bring_up(hil);
  auto controller = make_controller(scenario);
  controller.reset();
  const sim::Reference& reference = offline.reference();
  const std::int64_t periods = offline.period_count();
  ASSERT_EQ(trace.rows(), static_cast<std::size_t>(periods + 1));
  std::vector<double> commands;
  for (std::int64_t k = 0; k <= periods; ++k) {
    const ReadResult r = hil.read(k);
    ASSERT_EQ(r.flags, kHardwareOk) << "tick " << k;
    ASSERT_EQ(hil.read_measurement().tick, k);
    const double t = static_cast<double>(k) * scenario.simulation.control_period_s;
    const control::Command c = controller.update(r.measurement, sim::evaluate(reference, t));
    commands.push_back(c.voltage_V);
    ASSERT_EQ(hil.write(k, c.voltage_V).flags, kHardwareOk);
    // The plant's truth, as the trace recorded it.
    const auto& m = hil.read_measurement();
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
  EXPECT_EQ(hil.packet_counters().rejected_total(), 0u);
  plant.stop();
  EXPECT_EQ(plant.server().stats().commands_applied, static_cast<std::uint64_t>(periods + 1));
  EXPECT_EQ(plant.server().stats().periods_without_command, 0u);
  EXPECT_EQ(plant.server().packet_counters().rejected_total(), 0u);
}

TEST(Hil, ReadAndWriteAllocateNothing) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  HilBackend hil(key, options_for(scenario, plant.endpoint(), HilMode::kLockstep));
  bring_up(hil);
  hydrosteer::testing::AllocationScope scope;
  for (std::int64_t k = 0; k < 100; ++k) {
    (void)hil.read(k);
    (void)hil.write(k, 0.1);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(Hil, NoPlantServerGivesAClearErrorWithinTheConnectTimeout) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  // A bound socket nobody answers on.
  UdpSocket silent = UdpSocket::bind(parse_endpoint("127.0.0.1:0"));
  HilBackendOptions o = options_for(scenario, silent.local_endpoint(), HilMode::kFree);
  o.connect_timeout_s = 0.3;
  try {
    HilBackend hil(generate_key(), o);
    bring_up(hil);
    ADD_FAILURE() << "connected to nobody";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no plant-server answered"), std::string::npos);
  }
}

TEST(Hil, AControllerWithAnotherKeyIsNeverServed) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  ServedPlant plant(scenario, generate_key());
  HilBackendOptions o = options_for(scenario, plant.endpoint(), HilMode::kLockstep);
  o.connect_timeout_s = 0.3;
  EXPECT_THROW({ HilBackend hil(generate_key(), o); bring_up(hil); }, std::runtime_error);
  plant.stop();
  EXPECT_EQ(plant.server().stats().sessions, 0u);
  EXPECT_GE(plant.server().packet_counters().rejected_for(RejectReason::kAuthenticationFailed), 1u);
}

TEST(Hil, AHelloWithAnotherControlPeriodIsRefused) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  HilBackendOptions o = options_for(scenario, plant.endpoint(), HilMode::kLockstep);
  o.control_period_s = 2e-3;
  o.connect_timeout_s = 0.3;
  EXPECT_THROW({ HilBackend hil(key, o); bring_up(hil); }, std::runtime_error);
  plant.stop();
  EXPECT_GE(plant.server().stats().hellos_refused, 1u);
  // Refused, so never counted as accepted (issue 22 item 8), and no challenge was drawn.
  EXPECT_EQ(plant.server().packet_counters().accepted, 0u);
  EXPECT_GE(plant.server().packet_counters().rejected_for(RejectReason::kHelloRefused), 1u);
  EXPECT_EQ(plant.server().stats().challenges_sent, 0u);
  EXPECT_EQ(plant.server().stats().sessions, 0u);
}

TEST(Hil, TheLinkIsLostAfterTheSupervisorsStaleCount) {
  // One count, one default: the backend flags kLinkLost where the supervisor's dropout rule
  // acts (docs/realtime.md: after max_stale_ticks = 3 stale ticks; the backend's own default
  // was 5 while the supervisor latched after 3).
  EXPECT_EQ(HilBackendOptions{}.max_stale_ticks,
            static_cast<std::uint32_t>(SupervisorSettings{}.max_stale_ticks));
  EXPECT_EQ(SupervisorSettings{}.max_stale_ticks, 3);
}

}  // namespace
}  // namespace hydrosteer::rt
