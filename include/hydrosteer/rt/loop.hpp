#pragma once
/// \file
/// The fixed-rate real-time loop, a template over the backend (HardwareInterface) and the
/// controller (control::ControllerLike): the same controller type and the same update() as in
/// the simulator.
///
/// Schedule: tick k is due at t0 + k T on CLOCK_MONOTONIC; the loop sleeps with
/// clock_nanosleep(TIMER_ABSTIME) to that absolute time, so lateness never accumulates (no
/// drift: a late tick does not move the next one). Per tick:
///   1. wake; wake-up latency = wake - due
///   2. take new gains from the mailbox, if any (a tick boundary; bumpless for PID)
///   3. read(k)                  -> measurement (backend; fault injection wraps it)
///   4. reference r(k T)
///   5. controller.update        -> command
///   6. supervisor               -> the command to write (or the safe / ramped one)
///   7. write(k, command)
///   8. push the tick's record into the log ring (a full ring counts a lost record)
/// Then the overrun rule: if the tick ended after tick k+1 was due, that is an overrun,
/// handled by the policy: continue (run the late ticks back to back, keeping t0 + k T), skip
/// (jump to the next slot still in the future; the skipped ticks are counted and the plant
/// keeps the held command), or stop_safely (latch an overrun fault, write the safe command and
/// end the run).
///
/// Nothing in the tick allocates, locks, throws or does I/O (tests count allocations); other
/// threads talk to it only through atomics, the gain mailbox and the log rings.

#include <atomic>
#include <cstdint>
#include <type_traits>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/rt/gain_mailbox.hpp"
#include "hydrosteer/rt/hardware.hpp"
#include "hydrosteer/rt/realtime_setup.hpp"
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

/// Runs the loop on the calling thread until last_tick, a stop request or the overrun policy
/// ends it; then writes the safe command once. The controller is reset first.
template <HardwareInterface H, control::ControllerLike C>
LoopResult run_loop(H& hardware, C& controller, const sim::Reference& reference,
                    Supervisor& supervisor, LogSink sink, LoopControl& control,
                    const LoopSettings& settings) noexcept {
  constexpr std::size_t kSignals = C::kSignalNames.size();
  static_assert(kSignals <= kMaxLoggedSignals, "raise kMaxLoggedSignals");
  const auto period_ns = static_cast<std::int64_t>(settings.period_s * 1.0e9 + 0.5);
  LoopResult result;
  controller.reset();
  std::uint32_t clears_seen = control.clear_fault_requests.load(std::memory_order_relaxed);
  std::uint32_t faults_before = 0;
  std::uint32_t write_flags = 0;
  bool was_faulted = false;
  const auto event = [&](std::int64_t tick, EventKind kind, std::uint32_t code,
                         std::int64_t detail) noexcept {
    if (!sink.events.try_push(LogEvent{tick, kind, code, detail})) ++result.events_lost;
  };

  // t0 one period ahead, so the first wake-up is a real sleep like every other.
  const std::int64_t t0 = monotonic_now_ns() + period_ns;
  result.t0_ns = t0;
  std::int64_t k = 0;
  while (true) {
    if (settings.last_tick >= 0 && k > settings.last_tick) {
      result.stop_reason = StopReason::kDurationReached;
      break;
    }
    if (control.stop.load(std::memory_order_acquire)) {
      result.stop_reason =
          static_cast<StopReason>(control.stop_reason.load(std::memory_order_relaxed));
      break;
    }
    const std::int64_t due = t0 + k * period_ns;
    sleep_until_ns(due);
    const std::int64_t wake = monotonic_now_ns();

    const std::uint32_t clears = control.clear_fault_requests.load(std::memory_order_relaxed);
    if (clears != clears_seen) {
      clears_seen = clears;
      if (supervisor.faulted()) {
        supervisor.clear();
        controller.reset();  // its state followed a plant it did not drive
        event(k, EventKind::kFaultCleared, 0, 0);
        was_faulted = false;
      }
    }
    if (const GainsRequest* request = control.gains.poll()) {
      if (detail::apply_gains(controller, request->gains)) {
        ++result.gains_applied;
        event(k, EventKind::kGainsApplied, request->sequence, 0);
      } else {
        ++result.gains_refused;
        event(k, EventKind::kGainsRefused, request->sequence, 0);
      }
    }

    const ReadResult read = hardware.read(k);
    const std::uint32_t faults_now = detail::active_faults_of(hardware);
    if (faults_now != faults_before) {
      for (std::uint32_t i = 0; i < 32; ++i) {
        const std::uint32_t bit = 1u << i;
        if ((faults_now & bit) && !(faults_before & bit)) event(k, EventKind::kFaultInjected, i, 0);
        if (!(faults_now & bit) && (faults_before & bit)) {
          event(k, EventKind::kFaultInjectionEnded, i, 0);
        }
      }
      faults_before = faults_now;
    }
    const double t_k = static_cast<double>(k) * settings.period_s;
    const control::ReferenceSample ref = sim::evaluate(reference, t_k);
    const std::int64_t controller_start = monotonic_now_ns();
    const control::Command command = controller.update(read.measurement, ref);
    if (control::is_dropped_sample(command.fault)) {
      ++result.dropped_samples;
      control.dropped_samples.store(result.dropped_samples, std::memory_order_relaxed);
    }
    const double to_write = supervisor.check(SupervisorInput{
        k, &read, write_flags, static_cast<std::uint8_t>(command.fault), command.voltage_V,
        wake - due});
    const std::int64_t controller_end = monotonic_now_ns();
    const WriteResult written = hardware.write(k, to_write);
    write_flags = written.flags;
    const std::int64_t end = monotonic_now_ns();

    if (supervisor.faulted() && !was_faulted) {
      was_faulted = true;
      event(k, EventKind::kFaultLatched, supervisor.first_reason(), 0);
    }

    LogRecord record;
    record.tick = k;
    record.due_ns = due - t0;
    record.wake_ns = wake - t0;
    record.end_ns = end - t0;
    record.controller_ns = controller_end - controller_start;
    record.measurement = read.measurement;
    record.reference = ref;
    record.command_V = command.voltage_V;
    record.written_V = to_write;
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
    if (!sink.records.try_push(record)) {
      ++result.records_lost;
      control.records_lost.store(result.records_lost, std::memory_order_relaxed);
    }
    ++result.ticks_run;
    result.last_tick = k;
    control.ticks.store(result.ticks_run, std::memory_order_relaxed);
    control.supervisor_state.store(static_cast<std::uint32_t>(supervisor.state()),
                                   std::memory_order_relaxed);
    control.supervisor_reason.store(supervisor.first_reason(), std::memory_order_relaxed);
    control.fault_tick.store(supervisor.fault_tick(), std::memory_order_relaxed);

    // Overrun: the tick ended after the next one was due.
    const std::int64_t next_due = due + period_ns;
    std::int64_t next = k + 1;
    if (end > next_due) {
      ++result.overruns;
      control.overruns.store(result.overruns, std::memory_order_relaxed);
      if (settings.overrun_policy == OverrunPolicy::kStopSafely) {
        supervisor.latch(k, kReasonOverrun);
        if (!was_faulted) event(k, EventKind::kFaultLatched, kReasonOverrun, 0);
        was_faulted = true;
        event(k, EventKind::kOverrun, 0, 0);
        result.stop_reason = StopReason::kOverrunPolicy;
        break;
      }
      if (settings.overrun_policy == OverrunPolicy::kSkip) {
        const std::int64_t now_slot = (end - t0) / period_ns + 1;  // first slot in the future
        next = std::max(next, now_slot);
        if (settings.last_tick >= 0) next = std::min(next, settings.last_tick + 1);
        result.skipped_ticks += next - (k + 1);
      }
      event(k, EventKind::kOverrun, 0, next - (k + 1));
    }
    k = next;
  }
  event(result.last_tick + 1, EventKind::kStopRequested,
        static_cast<std::uint32_t>(result.stop_reason), 0);
  // A clean stop leaves the valve safe.
  (void)hardware.write(result.last_tick + 1, hardware.safe_voltage());
  return result;
}

}  // namespace hydrosteer::rt
