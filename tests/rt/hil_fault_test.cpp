// Packet-side faults on the HIL link (lockstep, so every run is deterministic): a burst of
// packet loss, a corrupted packet, a replayed packet and a delay spike, injected on the plant's
// measurements or the controller's commands. Each shows what the backend reports to the
// supervisor, within how many ticks, and that nothing rejected is ever applied.
#include <vector>

#include <gtest/gtest.h>

#include "hil_support.hpp"

namespace hydrosteer::rt {
namespace {

using namespace hydrosteer::rt::testing;

constexpr std::uint32_t kMaxStale = 3;

struct TickLog {
  std::vector<std::uint32_t> flags;
  std::vector<std::int64_t> measured_tick;  ///< tick of the measurement read returned
};

/// Runs `ticks` lockstep ticks with a small constant command; logs each read.
TickLog run_lockstep(HilBackend& hil, std::int64_t ticks) {
  TickLog log;
  for (std::int64_t k = 0; k < ticks; ++k) {
    const ReadResult r = hil.read(k);
    log.flags.push_back(r.flags);
    log.measured_tick.push_back(hil.read_measurement().tick);
    (void)hil.write(k, 0.2);
  }
  return log;
}

HilBackendOptions lockstep_options(const sim::Scenario& s, const UdpEndpoint& plant,
                                   LinkFaultSpec command_faults = {}) {
  HilBackendOptions o = options_for(s, plant, HilMode::kLockstep);
  o.max_stale_ticks = kMaxStale;
  o.reply_window_periods = 30.0;  // 30 ms: a loaded host must not add stale ticks here
  o.faults = command_faults;
  return o;
}

std::int64_t first_tick_with(const TickLog& log, std::uint32_t flag, std::int64_t from = 0) {
  for (std::size_t k = static_cast<std::size_t>(from); k < log.flags.size(); ++k) {
    if ((log.flags[k] & flag) != 0) return static_cast<std::int64_t>(k);
  }
  return -1;
}

TEST(HilFaults, BurstOfLostMeasurementsRaisesLinkLostAfterMaxStaleTicksThenRecovers) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  LinkFaultSpec faults;
  faults.loss_start_tick = 50;
  faults.loss_ticks = 20;
  ServedPlant plant(scenario, key, faults);
  HilBackend hil(key, lockstep_options(scenario, plant.endpoint()));
  bring_up(hil);
  const TickLog log = run_lockstep(hil, 120);
  // Ticks 50..69 get no measurement: held, flagged stale, for kMaxStale ticks; then link lost.
  EXPECT_EQ(first_tick_with(log, kMeasurementStale), 50);
  EXPECT_EQ(first_tick_with(log, kLinkLost), 50 + kMaxStale);
  for (std::int64_t k = 50; k < 70; ++k) EXPECT_EQ(log.measured_tick[k], 49) << k;  // held
  for (std::int64_t k = 50 + kMaxStale; k < 70; ++k) EXPECT_NE(log.flags[k] & kLinkLost, 0u) << k;
  // Fresh again from tick 70, without any flag.
  for (std::int64_t k = 70; k < 120; ++k) {
    EXPECT_EQ(log.flags[k], kHardwareOk) << k;
    EXPECT_EQ(log.measured_tick[k], k);
  }
  plant.stop();
  EXPECT_EQ(plant.server().fault_counters().dropped, 20u);
  // The plant kept stepping with the commands it received: nothing lost on its side.
  EXPECT_EQ(plant.server().stats().periods_without_command, 0u);
}

TEST(HilFaults, BurstOfLostCommandsHoldsTheValveAndRaisesLinkLost) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  LinkFaultSpec faults;
  faults.loss_start_tick = 30;
  faults.loss_ticks = 10;
  HilBackend hil(key, lockstep_options(scenario, plant.endpoint(), faults));
  bring_up(hil);
  const TickLog log = run_lockstep(hil, 80);
  // Command 30 is lost, so measurement 31 never comes: stale from 31, link lost from 31 + 3.
  EXPECT_EQ(first_tick_with(log, kMeasurementStale), 31);
  EXPECT_EQ(first_tick_with(log, kLinkLost), 31 + kMaxStale);
  EXPECT_EQ(first_tick_with(log, kMeasurementStale, 41), -1);  // recovered once commands flow
  EXPECT_EQ(log.measured_tick[79], 79);
  plant.stop();
  // The plant held the last voltage over the 10 periods whose commands were lost.
  EXPECT_EQ(plant.server().stats().periods_without_command, 10u);
}

TEST(HilFaults, CorruptedMeasurementIsRejectedAndFlaggedNeverApplied) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  LinkFaultSpec faults;
  faults.corrupt_tick = 40;
  ServedPlant plant(scenario, key, faults);
  HilBackend hil(key, lockstep_options(scenario, plant.endpoint()));
  bring_up(hil);
  const TickLog log = run_lockstep(hil, 60);
  EXPECT_EQ(first_tick_with(log, kPacketRejected), 40);
  EXPECT_NE(log.flags[40] & kMeasurementStale, 0u);
  EXPECT_EQ(log.measured_tick[40], 39);  // the corrupted instant was not used
  EXPECT_EQ(first_tick_with(log, kPacketRejected, 41), -1);
  EXPECT_EQ(log.measured_tick[59], 59);
  EXPECT_EQ(hil.packet_counters().rejected_for(RejectReason::kAuthenticationFailed), 1u);
  EXPECT_EQ(hil.packet_counters().rejected_total(), 1u);
}

TEST(HilFaults, ReplayedMeasurementIsRejectedAndTheNewerOneKept) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  LinkFaultSpec faults;
  faults.replay_tick = 25;  // measurement 24 is sent again right after 25
  ServedPlant plant(scenario, key, faults);
  HilBackend hil(key, lockstep_options(scenario, plant.endpoint()));
  bring_up(hil);
  const TickLog log = run_lockstep(hil, 40);
  for (std::int64_t k = 0; k < 40; ++k) EXPECT_EQ(log.measured_tick[k], k) << k;
  // The replay arrives after measurement 25 was read, so tick 26's read reports it.
  const std::int64_t flagged = first_tick_with(log, kPacketRejected);
  EXPECT_TRUE(flagged == 25 || flagged == 26) << flagged;
  EXPECT_EQ(hil.packet_counters().rejected_for(RejectReason::kReplayed), 1u);
  EXPECT_EQ(hil.packet_counters().rejected_total(), 1u);
}

TEST(HilFaults, ReplayedCommandIsRejectedByThePlant) {
  const sim::Scenario scenario = paper_nominal_scenario(0.2);
  const PreSharedKey key = generate_key();
  ServedPlant plant(scenario, key);
  LinkFaultSpec faults;
  faults.replay_tick = 20;
  HilBackend hil(key, lockstep_options(scenario, plant.endpoint(), faults));
  bring_up(hil);
  const TickLog log = run_lockstep(hil, 40);
  for (std::int64_t k = 0; k < 40; ++k) EXPECT_EQ(log.flags[k], kHardwareOk) << k;
  plant.stop();
  EXPECT_EQ(plant.server().packet_counters().rejected_for(RejectReason::kReplayed), 1u);
  EXPECT_EQ(plant.server().stats().commands_applied, 40u);  // each tick's command once
}

TEST(HilFaults, DelaySpikeOfMeasurementsRaisesLinkLostThenTheBurstIsSuperseded) {
  const sim::Scenario scenario = paper_nominal_scenario(0.5);
  const PreSharedKey key = generate_key();
  LinkFaultSpec faults;
  faults.delay_tick = 50;
  faults.delay_s = 0.300;  // with 30 ms reply waits about 10 ticks of silence
  ServedPlant plant(scenario, key, faults);
  HilBackend hil(key, lockstep_options(scenario, plant.endpoint()));
  bring_up(hil);
  const TickLog log = run_lockstep(hil, 200);
  EXPECT_EQ(first_tick_with(log, kMeasurementStale), 50);
  EXPECT_EQ(first_tick_with(log, kLinkLost), 50 + kMaxStale);
  // After the spike the held measurements arrive in one burst; only the newest is used, and
  // the loop is back in step with fresh measurements well before the end.
  for (std::int64_t k = 1; k < 200; ++k) EXPECT_GE(log.measured_tick[k], log.measured_tick[k - 1]);
  EXPECT_EQ(log.measured_tick[199], 199);
  EXPECT_EQ(log.flags[199], kHardwareOk);
  plant.stop();
  EXPECT_GE(plant.server().fault_counters().delayed, 1u);
}

}  // namespace
}  // namespace hydrosteer::rt
