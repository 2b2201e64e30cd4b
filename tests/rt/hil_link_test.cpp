// The HIL link under what a real network and a real plant process do (issue 22, items 1-4):
// lost, corrupted and late packets and a dead plant server end the run on time (per-tick
// deadlines from the control period, no busy wait); no captured packet opens a session (the
// handshake's freshness); free mode agrees on tick 0, tells a controller's stall from lost
// packets and fills every output column; and the figures at realistic loss rates. Every plant
// server runs on 127.0.0.1 in a thread of the test and is stopped by it.
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "hil_support.hpp"
#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/rt/clock.hpp"
#include "hydrosteer/rt/log_convert.hpp"
#include "rt_test_support.hpp"

namespace hydrosteer::rt {
namespace {

using namespace hydrosteer::rt::testing;

/// A plant server in a thread that the test can kill outright (the server and its socket are
/// destroyed: the controller's packets then draw "port unreachable", as after a SIGKILL).
class KillablePlant {
 public:
  KillablePlant(const sim::Scenario& scenario, const PreSharedKey& key, LinkFaultSpec faults = {},
                int max_sessions = 0)
      : simulator_(make_plant(scenario)) {
    server_.emplace(simulator_, key,
                    PlantServerOptions{parse_endpoint("127.0.0.1:0"), 1.0, max_sessions, faults});
    endpoint_ = server_->local_endpoint();
    thread_ = std::thread([this] { server_->serve(stop_); });
  }
  ~KillablePlant() { kill(); }
  [[nodiscard]] UdpEndpoint endpoint() const { return endpoint_; }
  void kill() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (server_) {
      stats_ = server_->stats();
      counters_ = server_->packet_counters();
      fault_counters_ = server_->fault_counters();
    }
    server_.reset();
  }
  /// After kill().
  [[nodiscard]] const PlantServerStats& stats() const { return stats_; }
  [[nodiscard]] const PacketCounters& counters() const { return counters_; }
  [[nodiscard]] const LinkFaultCounters& fault_counters() const { return fault_counters_; }

 private:
  sim::Simulator simulator_;
  std::optional<PlantServer> server_;
  UdpEndpoint endpoint_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  PlantServerStats stats_;
  PacketCounters counters_;
  LinkFaultCounters fault_counters_;
};

struct LinkRun {
  SessionResult session;
  LogContents log;
  double wall_s = 0.0;
  std::uint64_t stale_reads = 0;
  std::uint64_t late = 0;
  std::uint64_t lost = 0;
};

/// A whole session against `endpoint`, with [faults] `faults` on the controller side.
LinkRun run_link_session(const sim::Scenario& scenario, const PreSharedKey& key,
                         const UdpEndpoint& endpoint, HilMode mode,
                         std::vector<FaultSpec> faults = {},
                         const std::function<void(SessionConfig&)>& adjust = {},
                         const std::function<void()>& during = {},
                         double reply_window_periods = HilBackendOptions{}.reply_window_periods) {
  TempDir dir;
  SessionConfig config = session_for(scenario, dir.path());
  config.faults = std::move(faults);
  if (adjust) adjust(config);
  HilBackendOptions options = options_for(scenario, endpoint, mode);
  // The backend flags the link lost where the supervisor's dropout rule acts (as `run` does).
  options.max_stale_ticks = static_cast<std::uint32_t>(config.supervisor.max_stale_ticks);
  options.reply_window_periods = reply_window_periods;
  HilBackend backend(key, options);
  control::AbsmcDo controller = make_controller(scenario);
  LoopControl control;
  LinkRun run;
  std::thread side;
  config.on_started = [&] {
    if (during) side = std::thread(during);
  };
  const std::int64_t start = monotonic_now_ns();
  run.session = run_session(backend, controller, make_reference(scenario), config, control);
  run.wall_s = static_cast<double>(monotonic_now_ns() - start) * 1e-9;
  if (side.joinable()) side.join();
  run.log = read_log(config.log_file);
  run.stale_reads = backend.stale_reads();
  run.late = backend.late_measurements();
  run.lost = backend.link_counters().lost;
  return run;
}

std::int64_t latched_tick(const SessionResult& s, std::uint32_t* reason = nullptr) {
  for (const auto& e : s.events) {
    if (e.kind == EventKind::kFaultLatched) {
      if (reason != nullptr) *reason = e.code;
      return e.tick;
    }
  }
  return -1;
}

/// How long after its planned end a run may finish in these tests. By design it is the reply
/// window (0.5 ms) plus the close wait (50 ms) plus the session's start (ms); the rest is a
/// margin for this shared 2-core machine, whose host stalled a run by 1.6 s under `ctest -j2`
/// while other builds ran. A defect is orders of magnitude beyond it: before, a lost packet
/// cost 1 s per read and write, and a 2 s run was still going after 10 minutes.
constexpr double kEndMargin_s = 5.0;

// --- item 1: lockstep survives lost, corrupt and late packets, and a dead plant --------------

TEST(HilLink, LockstepRunsEndOnTimeThroughLostCorruptAndLatePackets) {
  const sim::Scenario scenario = paper_nominal_scenario(1.0);  // 1001 ticks
  const PreSharedKey key = generate_key();
  struct Case {
    const char* name;
    FaultKind kind;
    double duration_s;
    std::int64_t stale_at_least;  ///< ticks the fault makes stale, at the least
  };
  const std::vector<Case> cases{{"packet_loss", PacketLossFault{}, 0.010, 10},
                                {"corrupt_packet", CorruptPacketFault{}, 0.001, 1},
                                {"delay_spike", DelaySpikeFault{}, 0.020, 10}};
  for (const Case& c : cases) {
    KillablePlant plant(scenario, key);
    const LinkRun run = run_link_session(scenario, key, plant.endpoint(), HilMode::kLockstep,
                                         {FaultSpec{c.name, c.kind, 0.5, c.duration_s}});
    plant.kill();
    SCOPED_TRACE(c.name);
    // The whole run, on time: 1 s of ticks plus a bounded end (was: 1 s per lost answer).
    EXPECT_EQ(run.session.loop.stop_reason, StopReason::kDurationReached);
    EXPECT_EQ(run.session.loop.last_tick, 1000);
    EXPECT_LT(run.wall_s, 1.0 + kEndMargin_s);
    EXPECT_EQ(run.log.records.size(), 1001u);
    // Each lost or late answer is a stale tick the supervisor counted.
    EXPECT_GE(run.session.loop.stale_ticks, c.stale_at_least);
    std::printf("[ lockstep %s ] ended after %.3f s, %lld stale ticks, latched at %lld\n", c.name,
                run.wall_s, static_cast<long long>(run.session.loop.stale_ticks),
                static_cast<long long>(latched_tick(run.session)));
  }
}

TEST(HilLink, ADeadPlantServerEndsTheRunOnTimeWithoutBusyWaiting) {
  const sim::Scenario scenario = paper_nominal_scenario(2.0);
  const PreSharedKey key = generate_key();
  KillablePlant plant(scenario, key);
  const LinkRun run = run_link_session(
      scenario, key, plant.endpoint(), HilMode::kLockstep, {}, {}, [&plant] {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        plant.kill();  // as `kill -9` of plant-server: its socket is gone
      });
  EXPECT_EQ(run.session.loop.stop_reason, StopReason::kDurationReached);
  EXPECT_EQ(run.session.loop.last_tick, 2000);
  EXPECT_LT(run.wall_s, 2.0 + kEndMargin_s);
  std::uint32_t reason = 0;
  EXPECT_GE(latched_tick(run.session, &reason), 0);
  EXPECT_EQ(reason, static_cast<std::uint32_t>(kReasonLinkLoss));
  EXPECT_EQ(run.log.records.back().written_V, 0.0);
  // Waiting, not spinning: the loop's thread used a small part of its wall time. Its own work
  // (controller, sealing, the stale tick's handling) is 6-15 % of the wall time at 1 kHz, about
  // as with the plant alive (measured, Release and ASan+UBSan, the machine idle and with both
  // cores kept busy); a busy wait for the reply (UdpSocket::wait_readable polling with a zero
  // timeout until its deadline, tried as a mutation) takes 36-42 %, idle or loaded. The bound
  // sits between the two.
  const double cpu_fraction = static_cast<double>(run.session.loop.cpu_time_ns) /
                              static_cast<double>(run.session.loop.wall_time_ns);
  EXPECT_LT(cpu_fraction, 0.25) << "loop thread CPU " << cpu_fraction * 100 << " % of wall";
  std::printf("[ dead plant ] 2 s lockstep run, plant killed at 0.5 s: ended after %.3f s, loop "
              "CPU %.1f %% of wall\n",
              run.wall_s, cpu_fraction * 100.0);
}

// --- item 2: the handshake proves freshness -------------------------------------------------

/// A UDP relay between a controller and a plant server that records every datagram.
class RecordingRelay {
 public:
  explicit RecordingRelay(const UdpEndpoint& plant)
      : plant_(plant), socket_(UdpSocket::bind(parse_endpoint("127.0.0.1:0"))),
        thread_([this] { run(); }) {}
  ~RecordingRelay() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] UdpEndpoint endpoint() const { return socket_.local_endpoint(); }
  /// Datagrams the controller sent, in order (after the relay stopped).
  std::vector<std::vector<std::uint8_t>> from_controller() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return to_plant_;
  }

 private:
  void run() {
    std::array<std::uint8_t, kMaxWireSize + 1> buffer{};
    while (!stop_) {
      if (!socket_.wait_readable(10'000'000)) continue;
      UdpEndpoint from;
      while (const auto size = socket_.receive(buffer, &from)) {
        const std::span<const std::uint8_t> d(buffer.data(), std::min(*size, buffer.size()));
        if (from.port() == plant_.port()) {
          (void)socket_.send_to(d, controller_);
        } else {
          controller_ = from;
          to_plant_.emplace_back(d.begin(), d.end());
          (void)socket_.send_to(d, plant_);
        }
      }
    }
  }
  UdpEndpoint plant_;
  UdpEndpoint controller_;
  UdpSocket socket_;
  std::vector<std::vector<std::uint8_t>> to_plant_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// Sends every datagram to `plant` from a fresh socket and returns the types of what came back.
std::vector<PacketType> replay_all(const std::vector<std::vector<std::uint8_t>>& packets,
                                   const UdpEndpoint& plant) {
  UdpSocket attacker = UdpSocket::connect(plant);
  std::vector<PacketType> answers;
  std::array<std::uint8_t, kMaxWireSize + 1> buffer{};
  const auto collect = [&](std::int64_t wait_ns) {
    while (attacker.wait_readable(wait_ns)) {
      while (const auto size = attacker.receive(buffer)) {
        if (const auto h = decode_header(std::span<const std::uint8_t>(buffer.data(), *size))) {
          answers.push_back(h->type);
        }
      }
    }
  };
  for (const auto& p : packets) {
    (void)attacker.send(std::span<const std::uint8_t>(p.data(), p.size()));
    collect(200'000);  // 0.2 ms: as fast as the controller sent them
  }
  collect(100'000'000);
  return answers;
}

TEST(HilSecurity, ReplayingEveryPacketOfARecordedSessionOpensNoSession) {
  const sim::Scenario scenario = paper_nominal_scenario(0.1);
  const PreSharedKey key = generate_key();
  KillablePlant plant(scenario, key);
  RecordingRelay relay(plant.endpoint());
  {
    HilBackendOptions o = options_for(scenario, relay.endpoint(), HilMode::kLockstep);
    o.reply_window_periods = 100.0;  // this test is about the packets, not the timing
    HilBackend hil(key, o);
    bring_up(hil);
    for (std::int64_t k = 0; k <= 100; ++k) {
      (void)hil.read(k);
      (void)hil.write(k, 0.5);
    }
    hil.close();
  }
  const auto recorded = relay.from_controller();
  ASSERT_GE(recorded.size(), 103u);  // hello, confirm, 101 commands, goodbye
  // The same server, idle again after the recorded session ...
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::vector<PacketType> answers_idle = replay_all(recorded, plant.endpoint());
  // ... and a fresh server with the same key.
  KillablePlant fresh(scenario, key);
  const std::vector<PacketType> answers_fresh = replay_all(recorded, fresh.endpoint());
  plant.kill();
  fresh.kill();
  EXPECT_EQ(plant.stats().sessions, 1u);   // the recorded one, no other
  EXPECT_EQ(fresh.stats().sessions, 0u);
  EXPECT_EQ(fresh.stats().periods_stepped, 0u);
  EXPECT_EQ(plant.stats().periods_stepped, 100u);
  // A replayed hello draws a challenge, nothing else: no measurement ever streams back.
  for (const auto* answers : {&answers_idle, &answers_fresh}) {
    for (const PacketType t : *answers) EXPECT_EQ(t, PacketType::kChallenge);
  }
  EXPECT_GE(fresh.counters().rejected_for(RejectReason::kStaleHandshake), 1u);  // the confirm
  EXPECT_EQ(fresh.counters().accepted, 0u);
  std::printf("[ replay ] %zu recorded packets replayed: idle server answered %zu challenges, "
              "fresh server %zu; sessions opened: 0\n",
              recorded.size(), answers_idle.size(), answers_fresh.size());
}

TEST(HilSecurity, HellosReplayedEveryFiveMillisecondsDoNotLockOutARealController) {
  const sim::Scenario scenario = paper_nominal_scenario(0.1);
  const PreSharedKey key = generate_key();
  // Record a hello of a real controller.
  std::vector<std::vector<std::uint8_t>> hello;
  {
    KillablePlant recorder(scenario, key);
    RecordingRelay relay(recorder.endpoint());
    HilBackendOptions o = options_for(scenario, relay.endpoint(), HilMode::kLockstep);
    HilBackend hil(key, o);
    bring_up(hil);
    hil.close();
    hello.push_back(relay.from_controller().front());
  }
  KillablePlant plant(scenario, key, {}, /*max_sessions=*/1);
  std::atomic<bool> stop{false};
  std::thread attacker([&] {
    UdpSocket s = UdpSocket::connect(plant.endpoint());
    while (!stop) {
      (void)s.send(std::span<const std::uint8_t>(hello[0].data(), hello[0].size()));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  bool served = false;
  {
    HilBackendOptions o = options_for(scenario, plant.endpoint(), HilMode::kLockstep);
    o.reply_window_periods = 100.0;
    HilBackend hil(key, o);
    bring_up(hil);
    std::int64_t fresh = 0;
    for (std::int64_t k = 0; k <= 100; ++k) {
      fresh += (hil.read(k).flags & kMeasurementStale) == 0 ? 1 : 0;
      (void)hil.write(k, 0.5);
    }
    hil.close();
    served = fresh == 101;
  }
  stop = true;
  attacker.join();
  plant.kill();
  EXPECT_TRUE(served);
  EXPECT_EQ(plant.stats().sessions, 1u);  // the real controller's, not a replayed hello's
  EXPECT_GE(plant.stats().challenges_sent, 2u);
}

// --- item 3: free mode ------------------------------------------------------------------------

/// The supervisor made tolerant of stale ticks: these tests are about the data, not the latch.
void tolerant(SessionConfig& c) {
  c.supervisor.max_stale_ticks = 1000;
  c.supervisor.rejected_packets_to_latch = 0;
}

TEST(HilFree, BothEndsAgreeOnTickZeroAndEveryOutputColumnIsFilled) {
  const sim::Scenario scenario = paper_nominal_scenario(1.0);
  const PreSharedKey key = generate_key();
  KillablePlant plant(scenario, key);
  const LinkRun run =
      run_link_session(scenario, key, plant.endpoint(), HilMode::kFree, {}, tolerant);
  plant.kill();
  ASSERT_EQ(run.log.records.size(), 1001u);
  const double period = scenario.simulation.control_period_s;
  std::size_t fresh = 0;
  for (const LogRecord& r : run.log.records) {
    if ((r.read_flags & kMeasurementStale) == 0) {
      ++fresh;
      // A fresh read is the measurement of its own instant: the two clocks agree on tick 0.
      EXPECT_EQ(r.measurement.time_s, static_cast<double>(r.tick) * period) << r.tick;
    }
    EXPECT_TRUE(std::isfinite(r.applied_V)) << "applied_voltage_V missing at tick " << r.tick;
    EXPECT_TRUE(r.truth.available) << r.tick;
  }
  // Tick 0 agreed: no backlog of the plant's instants at the start (was: 102-168 queued, every
  // tick read a later instant than its own).
  EXPECT_EQ(run.log.records.front().measurement.time_s, 0.0);
  EXPECT_GE(static_cast<double>(fresh), 0.9 * 1001.0);
  // The summary columns from applied_voltage_V (was NaN in every row, 0 V peak).
  sim::TraceRecorder trace = to_trace(run.log.records, control::AbsmcDo::kSignalNames);
  double peak = 0.0;
  for (const double v : trace.column("applied_voltage_V")) peak = std::max(peak, std::abs(v));
  EXPECT_GT(peak, 0.5);
  std::printf("[ free ] 1001 ticks: %zu fresh, %llu stale (%llu lost, %llu late); peak |u| %.2f V\n",
              fresh, static_cast<unsigned long long>(run.stale_reads),
              static_cast<unsigned long long>(run.lost), static_cast<unsigned long long>(run.late),
              peak);
}

/// The HIL backend, with a host stall of `stall` in the read of `stall_tick`.
struct StallingHil {
  HilBackend& hil;
  std::int64_t stall_tick;
  std::chrono::milliseconds stall;
  bool stalled = false;
  void configure() { hil.configure(); }
  void activate() { hil.activate(); }
  void deactivate() noexcept { hil.deactivate(); }
  void on_schedule(std::int64_t t0, std::int64_t period) noexcept { hil.on_schedule(t0, period); }
  ReadResult read(std::int64_t tick) noexcept {
    if (!stalled && tick >= stall_tick) {
      stalled = true;
      std::this_thread::sleep_for(stall);
    }
    return hil.read(tick);
  }
  WriteResult write(std::int64_t tick, double v) noexcept { return hil.write(tick, v); }
  double safe_voltage() const noexcept { return hil.safe_voltage(); }
  PlantTruth truth() const noexcept { return hil.truth(); }
  AppliedReport reported_applied() const noexcept { return hil.reported_applied(); }
  double applied_voltage() const noexcept { return hil.applied_voltage(); }
  double applied_voltage(std::int64_t t) const noexcept { return hil.applied_voltage(t); }
};
static_assert(HardwareInterface<StallingHil>);

TEST(HilFree, AControllerStallIsNotTakenForLostPackets) {
  const sim::Scenario scenario = paper_nominal_scenario(0.6);
  const PreSharedKey key = generate_key();
  KillablePlant plant(scenario, key);
  TempDir dir;
  SessionConfig config = session_for(scenario, dir.path());
  tolerant(config);
  HilBackendOptions options = options_for(scenario, plant.endpoint(), HilMode::kFree);
  options.max_stale_ticks = static_cast<std::uint32_t>(config.supervisor.max_stale_ticks);
  HilBackend hil(key, options);
  StallingHil stalling{hil, 300, std::chrono::milliseconds(8)};
  control::AbsmcDo controller = make_controller(scenario);
  LoopControl control;
  const SessionResult session =
      run_session(stalling, controller, make_reference(scenario), config, control);
  plant.kill();
  const LogContents log = read_log(config.log_file);
  ASSERT_EQ(log.records.size(), 601u);
  // Ticks 300..307 ran back to back after the 8 ms stall; the plant kept stepping, so each
  // found its own instant queued: fresh, not stale (was: the newest instant taken at 300, then
  // 7 stale ticks that looked like lost packets and latched link loss).
  for (std::int64_t k = 301; k <= 306; ++k) {
    const LogRecord& r = log.records[static_cast<std::size_t>(k)];
    EXPECT_EQ(r.read_flags & kMeasurementStale, 0u) << k;
    EXPECT_EQ(r.measurement.time_s, static_cast<double>(k) * 1e-3) << k;
  }
  EXPECT_EQ(hil.link_counters().lost, 0u);
  (void)session;
}

}  // namespace
}  // namespace hydrosteer::rt

namespace hydrosteer::rt {
namespace {

// --- item 4: the link at realistic loss rates (docs/realtime.md, "HIL link under loss") ------

struct LossCase {
  const char* name;
  double probability;
  std::int64_t burst_start;
  std::int64_t burst_ticks;
};

struct Figure {
  double wall_s;
  std::uint64_t injected;
  std::uint64_t lost;
  std::uint64_t late;
  std::int64_t stale;
  std::int64_t latched;
  double rms_um;
  double peak_um;
};

/// RMS and peak tracking error (reference - true position) over ticks [from, to), um.
std::pair<double, double> tracking_error_um(const LogContents& log, std::int64_t from,
                                            std::int64_t to) {
  double sum = 0.0;
  double peak = 0.0;
  std::int64_t n = 0;
  for (const LogRecord& r : log.records) {
    if (r.tick < from || r.tick >= to) continue;
    const double e = r.reference.position_m - r.truth.position_m;
    sum += e * e;
    peak = std::max(peak, std::abs(e));
    ++n;
  }
  return {n > 0 ? 1e6 * std::sqrt(sum / static_cast<double>(n)) : 0.0, 1e6 * peak};
}

/// The supervisor of the figures: it rides through 10 stale ticks in a row (not the default 3),
/// so the figures show the link and the loop through 0.1 %, 1 % and a 5-packet burst; a
/// 50-packet burst latches link loss on its 11th tick. (With the default 3 a 5-packet burst
/// latches on its 4th tick: HilSessionFaults, tests/rt/hil_session_fault_test.cpp.)
constexpr int kFiguresRideThrough = 10;
/// Lockstep's reply window in the figures: 5 periods, so the host's stalls of the plant thread
/// (this shared VM wakes threads a median 0.1-1.7 ms late, p99 4-13 ms) do not add stale ticks
/// to the ones the injected losses make; the deadline is still per tick (docs/realtime.md).
constexpr double kFiguresReplyWindow = 5.0;
/// Tracking is compared with the loss-free run over the ticks before either latched, when
/// that is at least this many (a shorter window says more about the start-up than the link).
constexpr std::int64_t kMinComparedTicks = 500;

TEST(HilLinkFigures, FreeAndLockstepAtRealisticLossRates) {
  const sim::Scenario scenario = paper_nominal_scenario(2.0);  // 4.2.1, ABSMC-DO, 2001 ticks
  const PreSharedKey key = generate_key();
  const std::vector<LossCase> cases{{"none", 0.0, -1, 0},
                                    {"0.1 % random", 0.001, -1, 0},
                                    {"1 % random", 0.01, -1, 0},
                                    {"burst of 5", 0.0, 1000, 5},
                                    {"burst of 50", 0.0, 1000, 50}};
  std::printf("[ figures ] mode      loss           wall s  injected  lost  late  stale  latched  "
              "RMS um  (loss-free, same ticks)  peak um\n");
  for (const HilMode mode : {HilMode::kLockstep, HilMode::kFree}) {
    LogContents clean;
    std::int64_t clean_latched = -1;
    for (const LossCase& c : cases) {
      LinkFaultSpec measurement_loss;
      measurement_loss.loss_probability = c.probability;
      measurement_loss.loss_seed = 22;
      measurement_loss.loss_start_tick = c.burst_start;
      measurement_loss.loss_ticks = c.burst_ticks;
      KillablePlant plant(scenario, key, measurement_loss);
      const LinkRun run = run_link_session(
          scenario, key, plant.endpoint(), mode, {},
          [](SessionConfig& config) { config.supervisor.max_stale_ticks = kFiguresRideThrough; },
          {}, kFiguresReplyWindow);
      plant.kill();
      Figure f{};
      f.wall_s = run.wall_s;
      f.injected = plant.fault_counters().dropped;
      f.lost = run.lost;
      f.late = run.late;
      f.stale = run.session.loop.stale_ticks;
      f.latched = latched_tick(run.session);
      const bool loss_free = c.probability == 0.0 && c.burst_ticks == 0;
      if (loss_free) {
        clean = run.log;
        clean_latched = f.latched;
      }
      // Up to a latch the loop controls; after it the valve is safe and the piston stops.
      std::int64_t until = f.latched >= 0 ? f.latched : 2001;
      if (clean_latched >= 0) until = std::min(until, clean_latched);
      std::tie(f.rms_um, f.peak_um) = tracking_error_um(run.log, 0, until);
      const double clean_rms_um = tracking_error_um(clean, 0, until).first;
      std::printf("[ figures ] %-9s %-14s %6.3f  %8llu  %4llu  %4llu  %5lld  %7lld  %6.1f  (%6.1f)"
                  "                  %7.1f\n",
                  mode == HilMode::kFree ? "free" : "lockstep", c.name, f.wall_s,
                  static_cast<unsigned long long>(f.injected),
                  static_cast<unsigned long long>(f.lost), static_cast<unsigned long long>(f.late),
                  static_cast<long long>(f.stale), static_cast<long long>(f.latched), f.rms_um,
                  clean_rms_um, f.peak_um);
      SCOPED_TRACE(std::string(mode == HilMode::kFree ? "free, " : "lockstep, ") + c.name);
      // The run completes on time, whatever the link did.
      EXPECT_EQ(run.session.loop.last_tick, 2000);
      EXPECT_LT(f.wall_s, 2.0 + kEndMargin_s);
      // The counts match the injected faults: every dropped measurement is one the controller
      // counts lost (a gap in the plant's sequence numbers; one at the very end has no later
      // packet to show the gap), and every stale tick the supervisor counted is a lost or a
      // late measurement (late: the host delayed the plant beyond the tick; the last tick's
      // can still be in flight, +1).
      EXPECT_LE(f.lost, f.injected);
      EXPECT_GE(f.lost + 1, f.injected);
      EXPECT_GE(f.stale, static_cast<std::int64_t>(f.lost));
      EXPECT_LE(f.stale, static_cast<std::int64_t>(f.lost + f.late) + 1);
      if (c.burst_ticks > kFiguresRideThrough) {
        // A burst longer than the ride-through latches link loss when it is due (or earlier,
        // in free mode, if a stall of this host made the late measurements do it first).
        EXPECT_GE(f.latched, mode == HilMode::kLockstep ? c.burst_start + kFiguresRideThrough : 0);
        EXPECT_LE(f.latched, c.burst_start + kFiguresRideThrough);
      } else if (mode == HilMode::kLockstep && f.late == 0) {
        EXPECT_EQ(f.latched, -1);  // the injected losses alone are ridden through
      }
      // The tracking error before any latch, against the loss-free run over the same ticks.
      // Lockstep: at most twice its RMS plus 50 um. Free mode: at most four times plus 200 um;
      // there this host's late wake-ups, not the losses, set the error (a command sent more
      // than half a period late is applied a period late), and they vary from run to run (the
      // loss-free RMS ranged from 103 to 3025 um over this session's runs).
      const bool lockstep = mode == HilMode::kLockstep;
      if (until >= kMinComparedTicks) {
        EXPECT_LE(f.rms_um, lockstep ? 2.0 * clean_rms_um + 50.0 : 4.0 * clean_rms_um + 200.0);
      }
    }
  }
}

}  // namespace
}  // namespace hydrosteer::rt
