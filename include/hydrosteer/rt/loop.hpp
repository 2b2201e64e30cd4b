#pragma once
/// \file
/// The fixed-rate real-time loop, a template over the backend (HardwareInterface) and the
/// controller (control::ControllerLike): the same controller type and the same update() as in
/// the simulator. Its body reads as ros2_control's does, one line per part:
///
///     for each tick k:
///       stop?          the duration, a stop request (signal, `ctl stop`)
///       sleep          until t0 + k T on CLOCK_MONOTONIC (clock_nanosleep, TIMER_ABSTIME), so
///                      lateness never accumulates; wake-up latency = wake - due
///       requests       `ctl clear-fault` and new gains from the mailbox, at the tick boundary
///       read           hardware.read(k) (the fault injector wraps it)
///       update         the reference r(k T), controller.update, the supervisor's check: the
///                      command, or the safe / ramped one
///       write          hardware.write(k, command)
///       overrun policy the tick ended after tick k+1 was due: continue (the late ticks back
///                      to back, keeping t0 + k T), skip (jump to the next slot still in the
///                      future; the plant keeps the held command) or stop_safely (latch an
///                      overrun fault, end the run)
///       log            the tick's record into the log ring (a full ring counts a lost
///                      record), its events (fault edges, latches) into the event ring
///       statistics     the counters other threads read (LoopControl, lock-free)
///     then the safe command, once.
///
/// Each part is a small named piece below (loop::Schedule, loop::Requests, loop::Logger,
/// loop::Statistics, loop::OverrunRule); run_loop only calls them. Nothing in the tick
/// allocates, locks, throws or does I/O (tests count allocations); other threads talk to it only
/// through atomics, the gain mailbox and the log rings, so a non-real-time thread (the writer,
/// `ctl stats`, a browser panel) reads the statistics and the log without touching the loop.
///
/// The backend arrives active (hardware.hpp: configure, activate); run_session drives its
/// lifecycle around the loop.

#include <atomic>
#include <cstdint>
#include <type_traits>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/rt/clock.hpp"
#include "hydrosteer/rt/gain_mailbox.hpp"
#include "hydrosteer/rt/hardware.hpp"
#include "hydrosteer/rt/spsc_ring.hpp"
#include "hydrosteer/rt/supervisor.hpp"
#include "hydrosteer/rt/tick_record.hpp"
#include "hydrosteer/sim/reference.hpp"

namespace hydrosteer::rt {

enum class OverrunPolicy : std::uint8_t { kContinue = 0, kSkip = 1, kStopSafely = 2 };
[[nodiscard]] std::string_view policy_name(OverrunPolicy policy) noexcept;

enum class StopReason : std::uint32_t {
  kNone = 0,
  kDurationReached = 1,
  kSignal = 2,
  kControlCommand = 3,
  kOverrunPolicy = 4,
};
[[nodiscard]] std::string_view stop_reason_name(StopReason reason) noexcept;

/// New gains for the running controller, validated off the loop (the ctl server).
struct GainsRequest {
  control::ControllerConfig gains;
  std::uint32_t sequence = 0;
};

/// What other threads may ask of a running loop. All lock-free.
struct LoopControl {
  std::atomic<bool> stop{false};  ///< set by a signal handler or `ctl stop`
  std::atomic<std::uint32_t> stop_reason{0};  ///< StopReason of the request
  std::atomic<std::uint32_t> clear_fault_requests{0};  ///< incremented by `ctl clear-fault`
  /// `ctl trigger-fault` (and the panel's button): (serial << 8) | index of the [faults] entry
  /// to start now; the fault injector reads it at the next tick (a new serial is a new request).
  std::atomic<std::uint64_t> fault_trigger{0};
  GainMailbox<GainsRequest> gains;
  // Published by the loop for `ctl stats` (relaxed: monotonic counters, read for display).
  std::atomic<std::int64_t> ticks{0};
  std::atomic<std::int64_t> overruns{0};
  std::atomic<std::int64_t> records_lost{0};
  /// Ticks on which the controller dropped the sample (held its command; control::Fault).
  std::atomic<std::int64_t> dropped_samples{0};
  std::atomic<std::uint32_t> supervisor_state{0};
  std::atomic<std::uint32_t> supervisor_reason{0};
  std::atomic<std::int64_t> fault_tick{-1};

  void request_stop(StopReason reason) noexcept {
    stop_reason.store(static_cast<std::uint32_t>(reason), std::memory_order_relaxed);
    stop.store(true, std::memory_order_release);
  }
};

struct LoopSettings {
  double period_s = 1.0e-3;
  /// Run ticks 0..last_tick (as `simulate` records instants 0..K); < 0: until stopped.
  std::int64_t last_tick = -1;
  OverrunPolicy overrun_policy = OverrunPolicy::kContinue;
};

/// The loop's two rings: records (every tick) and events (rare).
struct LogSink {
  SpscRing<LogRecord>& records;
  SpscRing<LogEvent>& events;
};

struct LoopResult {
  std::int64_t t0_ns = 0;
  std::int64_t ticks_run = 0;      ///< records produced
  std::int64_t last_tick = -1;     ///< the last tick run
  std::int64_t overruns = 0;
  std::int64_t skipped_ticks = 0;
  std::int64_t records_lost = 0;   ///< ring full: must be 0
  /// Ticks on which the controller dropped a bad sample: it held its last command and
  /// predicted its estimators through the period (control/types.hpp); the supervisor rides
  /// through up to max_bad_samples of them in a row.
  std::int64_t dropped_samples = 0;
  std::int64_t events_lost = 0;
  StopReason stop_reason = StopReason::kNone;
  std::int64_t gains_applied = 0;
  std::int64_t gains_refused = 0;
  /// The supervisor when the loop ended (after the overrun policy's latch, if any).
  SupervisorState supervisor_state = SupervisorState::kRunning;
  std::uint32_t supervisor_reasons = 0;
  /// Ticks the supervisor saw a stale sample on (no fresh measurement: a lost or late packet,
  /// a dropout), since the start.
  std::int64_t stale_ticks = 0;
  /// CPU time the loop's thread used, and the wall time of the loop, ns (a loop that waits,
  /// never spins, uses a small fraction).
  std::int64_t cpu_time_ns = 0;
  std::int64_t wall_time_ns = 0;
};

namespace detail {
template <class H>
void fill_backend_fields(const H& hardware, LogRecord& record) noexcept {
  if constexpr (requires { { hardware.truth() } -> std::convertible_to<PlantTruth>; }) {
    record.truth = hardware.truth();
  }
  if constexpr (requires { { hardware.applied_voltage() } -> std::convertible_to<double>; }) {
    record.applied_V = hardware.applied_voltage();
  }
  if constexpr (requires { { hardware.link_counters() } -> std::convertible_to<LinkCounters>; }) {
    record.link = hardware.link_counters();
  }
  if constexpr (requires { { hardware.reported_applied() } -> std::convertible_to<AppliedReport>; }) {
    record.reported_applied = hardware.reported_applied();
  }
  if constexpr (requires { { hardware.active_faults() } -> std::convertible_to<std::uint32_t>; }) {
    record.active_faults = hardware.active_faults();
  }
}

template <class H>
[[nodiscard]] std::uint32_t active_faults_of(const H& hardware) noexcept {
  if constexpr (requires { { hardware.active_faults() } -> std::convertible_to<std::uint32_t>; }) {
    return hardware.active_faults();
  } else {
    return 0;
  }
}

/// Tells a backend that paces itself by the loop's schedule (the HIL link's per-tick
/// deadlines) when tick 0 is due.
template <class H>
void announce_schedule(H& hardware, std::int64_t t0_ns, std::int64_t period_ns) noexcept {
  if constexpr (requires { hardware.on_schedule(t0_ns, period_ns); }) {
    hardware.on_schedule(t0_ns, period_ns);
  }
}

/// Hands new gains to the controller if it takes gains of that type.
template <class C>
[[nodiscard]] bool apply_gains(C& controller, const control::ControllerConfig& config) noexcept {
  return std::visit(
      [&](const auto& gains) noexcept -> bool {
        if constexpr (requires { controller.set_gains(gains); }) {
          return controller.set_gains(gains);
        } else {
          return false;
        }
      },
      config);
}
}  // namespace detail

/// The parts of run_loop's body, each one job (the loop.hpp file comment).
namespace loop {

/// When each tick is due: t0 + k T on CLOCK_MONOTONIC, t0 one period after the start so the
/// first wake-up is a real sleep like every other.
class Schedule {
 public:
  explicit Schedule(double period_s) noexcept
      : period_ns_(seconds_to_ns(period_s)), t0_(monotonic_now_ns() + period_ns_) {}
  [[nodiscard]] std::int64_t t0_ns() const noexcept { return t0_; }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] std::int64_t due_ns(std::int64_t k) const noexcept { return t0_ + k * period_ns_; }
  /// Sleeps to tick k's due time (absolute: a late tick never moves the next); the wake time.
  [[nodiscard]] std::int64_t sleep_until_due(std::int64_t k) const noexcept {
    sleep_until_ns(due_ns(k));
    return monotonic_now_ns();
  }
  /// The first tick whose due time is after `now_ns`.
  [[nodiscard]] std::int64_t first_slot_after(std::int64_t now_ns) const noexcept {
    return (now_ns - t0_) / period_ns_ + 1;
  }

 private:
  std::int64_t period_ns_;
  std::int64_t t0_;
};

/// One tick's times, CLOCK_MONOTONIC ns.
struct TickTimes {
  std::int64_t due = 0;
  std::int64_t wake = 0;
  std::int64_t controller_start = 0;
  std::int64_t controller_end = 0;
  std::int64_t end = 0;  ///< after the write
};

/// Everything the loop hands the log: events and records into their rings (never blocking: a
/// full ring is counted), and the edges worth an event (injected faults starting and ending,
/// the supervisor latching).
class Logger {
 public:
  Logger(LogSink sink, LoopControl& control, LoopResult& result) noexcept
      : sink_(sink), control_(control), result_(result) {}

  void event(std::int64_t tick, EventKind kind, std::uint32_t code, std::int64_t detail) noexcept {
    if (!sink_.events.try_push(LogEvent{tick, kind, code, detail})) ++result_.events_lost;
  }
  /// An event for each injected fault that started or ended at tick k.
  void fault_injection_edges(std::int64_t tick, std::uint32_t faults_now) noexcept {
    if (faults_now == faults_before_) return;
    for (std::uint32_t i = 0; i < 32; ++i) {
      const std::uint32_t bit = 1u << i;
      if ((faults_now & bit) && !(faults_before_ & bit)) event(tick, EventKind::kFaultInjected, i, 0);
      if (!(faults_now & bit) && (faults_before_ & bit)) {
        event(tick, EventKind::kFaultInjectionEnded, i, 0);
      }
    }
    faults_before_ = faults_now;
  }
  /// The latch event when the supervisor went from running to faulted at tick k.
  void latch_edge(std::int64_t tick, const Supervisor& supervisor) noexcept {
    if (supervisor.faulted() && !was_faulted_) {
      was_faulted_ = true;
      event(tick, EventKind::kFaultLatched, supervisor.first_reason(), 0);
    }
  }
  /// After `ctl clear-fault`: the next latch is an edge again.
  void fault_cleared(std::int64_t tick) noexcept {
    event(tick, EventKind::kFaultCleared, 0, 0);
    was_faulted_ = false;
  }
  void record(const LogRecord& record) noexcept {
    if (!sink_.records.try_push(record)) {
      ++result_.records_lost;
      control_.records_lost.store(result_.records_lost, std::memory_order_relaxed);
    }
  }

 private:
  LogSink sink_;
  LoopControl& control_;
  LoopResult& result_;
  std::uint32_t faults_before_ = 0;
  bool was_faulted_ = false;
};

/// The counters of the run: kept in the LoopResult and published to LoopControl's atomics for
/// the other threads (relaxed: monotonic counters, read for display).
class Statistics {
 public:
  Statistics(LoopControl& control, LoopResult& result) noexcept
      : control_(control), result_(result) {}
  void dropped_sample() noexcept {
    ++result_.dropped_samples;
    control_.dropped_samples.store(result_.dropped_samples, std::memory_order_relaxed);
  }
  void overrun() noexcept {
    ++result_.overruns;
    control_.overruns.store(result_.overruns, std::memory_order_relaxed);
  }
  void tick_done(std::int64_t k, const Supervisor& supervisor) noexcept {
    ++result_.ticks_run;
    result_.last_tick = k;
    control_.ticks.store(result_.ticks_run, std::memory_order_relaxed);
    control_.supervisor_state.store(static_cast<std::uint32_t>(supervisor.state()),
                                    std::memory_order_relaxed);
    control_.supervisor_reason.store(supervisor.first_reason(), std::memory_order_relaxed);
    control_.fault_tick.store(supervisor.fault_tick(), std::memory_order_relaxed);
  }
  void gains(bool applied) noexcept { ++(applied ? result_.gains_applied : result_.gains_refused); }

 private:
  LoopControl& control_;
  LoopResult& result_;
};

/// What other threads asked for, taken at the tick boundary: a fault clear (`ctl clear-fault`)
/// and new gains (`ctl set-gains`, through the mailbox).
class Requests {
 public:
  explicit Requests(LoopControl& control) noexcept
      : control_(control),
        clears_seen_(control.clear_fault_requests.load(std::memory_order_relaxed)) {}

  /// Why the loop must stop before tick k (kNone: it goes on).
  [[nodiscard]] StopReason stop_before(std::int64_t k, std::int64_t last_tick) const noexcept {
    if (last_tick >= 0 && k > last_tick) return StopReason::kDurationReached;
    if (control_.stop.load(std::memory_order_acquire)) {
      return static_cast<StopReason>(control_.stop_reason.load(std::memory_order_relaxed));
    }
    return StopReason::kNone;
  }

  template <class C>
  void apply(std::int64_t k, C& controller, Supervisor& supervisor, Logger& logger,
             Statistics& statistics) noexcept {
    const std::uint32_t clears = control_.clear_fault_requests.load(std::memory_order_relaxed);
    if (clears != clears_seen_) {
      clears_seen_ = clears;
      if (supervisor.faulted()) {
        supervisor.clear();
        controller.reset();  // its state followed a plant it did not drive
        logger.fault_cleared(k);
      }
    }
    if (const GainsRequest* request = control_.gains.poll()) {
      const bool applied = detail::apply_gains(controller, request->gains);
      statistics.gains(applied);
      logger.event(k, applied ? EventKind::kGainsApplied : EventKind::kGainsRefused,
                   request->sequence, 0);
    }
  }

 private:
  LoopControl& control_;
  std::uint32_t clears_seen_;
};

/// The overrun rule: a tick that ended after the next one was due is an overrun, handled by
/// the policy. Returns the next tick to run, or -1 when the policy ends the run (stop_safely:
/// the supervisor latches an overrun fault first).
class OverrunRule {
 public:
  OverrunRule(const LoopSettings& settings, const Schedule& schedule) noexcept
      : policy_(settings.overrun_policy), last_tick_(settings.last_tick), schedule_(schedule) {}

  [[nodiscard]] std::int64_t next_tick(std::int64_t k, const TickTimes& times,
                                       Supervisor& supervisor, Logger& logger,
                                       Statistics& statistics, LoopResult& result) noexcept {
    std::int64_t next = k + 1;
    if (times.end <= schedule_.due_ns(next)) return next;
    statistics.overrun();
    if (policy_ == OverrunPolicy::kStopSafely) {
      supervisor.latch(k, kReasonOverrun);
      logger.latch_edge(k, supervisor);
      logger.event(k, EventKind::kOverrun, 0, 0);
      return -1;
    }
    if (policy_ == OverrunPolicy::kSkip) {
      next = std::max(next, schedule_.first_slot_after(times.end));
      if (last_tick_ >= 0) next = std::min(next, last_tick_ + 1);
      result.skipped_ticks += next - (k + 1);
    }
    logger.event(k, EventKind::kOverrun, 0, next - (k + 1));
    return next;
  }

 private:
  OverrunPolicy policy_;
  std::int64_t last_tick_;
  const Schedule& schedule_;
};

/// The tick's log record.
template <class H, class C>
[[nodiscard]] LogRecord make_record(std::int64_t k, const TickTimes& times, std::int64_t t0,
                                    const ReadResult& read, const control::ReferenceSample& ref,
                                    const control::Command& command, double written_V,
                                    const WriteResult& written, const Supervisor& supervisor,
                                    const H& hardware, const C& controller) noexcept {
  constexpr std::size_t kSignals = C::kSignalNames.size();
  static_assert(kSignals <= kMaxLoggedSignals, "raise kMaxLoggedSignals");
  LogRecord record;
  record.tick = k;
  record.due_ns = times.due - t0;
  record.wake_ns = times.wake - t0;
  record.end_ns = times.end - t0;
  record.controller_ns = times.controller_end - times.controller_start;
  record.measurement = read.measurement;
  record.reference = ref;
  record.command_V = command.voltage_V;
  record.written_V = written_V;
  detail::fill_backend_fields(hardware, record);
  record.read_flags = read.flags;
  record.write_flags = written.flags;
  record.stale_ticks = read.stale_ticks;
  record.supervisor_reasons = supervisor.reasons();
  record.supervisor_state = static_cast<std::uint8_t>(supervisor.state());
  record.controller_fault = static_cast<std::uint8_t>(command.fault);
  record.saturated = command.saturated ? 1 : 0;
  record.signal_count = static_cast<std::uint8_t>(kSignals);
  const auto signals = controller.signals();
  for (std::size_t i = 0; i < kSignals; ++i) record.signals[i] = signals[i];
  return record;
}

}  // namespace loop

/// Runs the loop on the calling thread until last_tick, a stop request or the overrun policy
/// ends it; then writes the safe command once. The controller is reset first; the backend
/// must be active (hardware.hpp).
template <HardwareInterface H, control::ControllerLike C>
LoopResult run_loop(H& hardware, C& controller, const sim::Reference& reference,
                    Supervisor& supervisor, LogSink sink, LoopControl& control,
                    const LoopSettings& settings) noexcept {
  LoopResult result;
  loop::Logger logger(sink, control, result);
  loop::Statistics statistics(control, result);
  loop::Requests requests(control);
  controller.reset();
  const loop::Schedule schedule(settings.period_s);
  loop::OverrunRule overrun(settings, schedule);
  result.t0_ns = schedule.t0_ns();
  const std::int64_t cpu_start = thread_cpu_time_ns();
  const std::int64_t wall_start = monotonic_now_ns();
  detail::announce_schedule(hardware, schedule.t0_ns(), schedule.period_ns());
  logger.event(0, EventKind::kLoopStarted, 0, schedule.t0_ns());
  std::uint32_t previous_write_flags = 0;
  for (std::int64_t k = 0; k >= 0;) {
    result.stop_reason = requests.stop_before(k, settings.last_tick);
    if (result.stop_reason != StopReason::kNone) break;
    loop::TickTimes times;
    times.due = schedule.due_ns(k);
    times.wake = schedule.sleep_until_due(k);                     // sleep
    requests.apply(k, controller, supervisor, logger, statistics);

    const ReadResult read = hardware.read(k);                     // read
    if ((read.flags & kMeasurementStale) != 0 || read.stale_ticks > 0) ++result.stale_ticks;
    logger.fault_injection_edges(k, detail::active_faults_of(hardware));

    const control::ReferenceSample ref =                           // update
        sim::evaluate(reference, static_cast<double>(k) * settings.period_s);
    times.controller_start = monotonic_now_ns();
    const control::Command command = controller.update(read.measurement, ref);
    if (control::is_dropped_sample(command.fault)) statistics.dropped_sample();
    const double to_write = supervisor.check(SupervisorInput{
        k, &read, previous_write_flags, static_cast<std::uint8_t>(command.fault),
        command.voltage_V, times.wake - times.due});
    times.controller_end = monotonic_now_ns();

    const WriteResult written = hardware.write(k, to_write);     // write
    previous_write_flags = written.flags;
    times.end = monotonic_now_ns();

    const std::int64_t next =                                      // overrun policy
        overrun.next_tick(k, times, supervisor, logger, statistics, result);
    logger.latch_edge(k, supervisor);                              // log
    logger.record(loop::make_record(k, times, schedule.t0_ns(), read, ref, command, to_write,
                                    written, supervisor, hardware, controller));
    statistics.tick_done(k, supervisor);                           // statistics
    if (next < 0) result.stop_reason = StopReason::kOverrunPolicy;
    k = next;
  }
  logger.event(result.last_tick + 1, EventKind::kStopRequested,
               static_cast<std::uint32_t>(result.stop_reason), 0);
  // A clean stop leaves the valve safe.
  (void)hardware.write(result.last_tick + 1, hardware.safe_voltage());
  result.supervisor_state = supervisor.state();
  result.supervisor_reasons = supervisor.reasons();
  result.cpu_time_ns = thread_cpu_time_ns() - cpu_start;
  result.wall_time_ns = monotonic_now_ns() - wall_start;
  return result;
}

}  // namespace hydrosteer::rt
