#pragma once
/// \file
/// Conversion of the loop's log, at the end of a run, into what `hydrosteer simulate` writes
/// (a sim::TraceRecorder: the io layer turns it into trace.csv / trace.mat / summary.json) plus
/// the runtime's own files: rt_trace.csv (per-tick timing, supervisor and fault columns) and
/// rt_stats.json (statistics, options, faults, gain changes).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/log_writer.hpp"
#include "hydrosteer/rt/loop.hpp"
#include "hydrosteer/model/plant_state.hpp"
#include "hydrosteer/rt/realtime_setup.hpp"
#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::rt {

/// Hands every logged tick to a simulator observer (sim::TraceRecorder, a metrics observer...)
/// exactly as Simulator::run hands its ticks. Truth fields are NaN for a backend without a
/// plant model.
template <class Observer>
void replay(std::span<const LogRecord> records, Observer& observer);

/// One row per logged tick, the same columns as simulate's trace.
[[nodiscard]] sim::TraceRecorder to_trace(std::span<const LogRecord> records,
                                          std::span<const std::string_view> signal_names);

/// rt_trace.csv: tick, time_s, due/wake/end (ns after t0), wakeup_latency_ns, tet_ns,
/// controller_ns, written_V, supervisor_state, supervisor_reasons, read_flags, write_flags,
/// stale_ticks, active_faults, packet counters.
[[nodiscard]] std::string rt_trace_csv(std::span<const LogRecord> records, double period_s);

/// A ctl gain request as it was handled, for rt_stats.json.
struct GainChange {
  std::uint32_t sequence = 0;
  std::string type;
  std::string outcome;  ///< "applied", "refused by the controller", "rejected: <reason>"
  std::int64_t tick = -1;  ///< the tick it was applied at (-1: not applied)
};

struct RunDescription {
  std::string version;           ///< hydrosteer::version()
  std::string git_commit;        ///< hydrosteer::git_commit()
  std::string backend;           ///< "sim", "hil", "comedi"
  std::string controller;        ///< type name
  double period_s = 1.0e-3;
  std::int64_t ticks_planned = -1;  ///< -1: until stopped
  OverrunPolicy overrun_policy = OverrunPolicy::kContinue;
  std::vector<FaultSpec> faults;
  RealtimeReport realtime;
};

/// rt_stats.json (pretty-printed). Keys: format, version, git_commit, backend, controller, period_s,
/// ticks, ticks_planned, overruns, skipped_ticks, dropped_samples, stale_ticks, loop_cpu_fraction,
/// overrun_policy, log_records_lost,
/// log_events_lost, records_written, wakeup_latency_us, period_jitter_us, tet_us,
/// controller_tet_us (each {p50, p99, p999, max}), realtime_options, packets, faults
/// {injected, supervisor {state, history}}, gain_changes, stop.
[[nodiscard]] std::string rt_stats_json(const RunDescription& run, const LoopResult& loop,
                                        const RunStatistics& stats,
                                        std::span<const LogEvent> events,
                                        std::span<const GainChange> gains);

template <class Observer>
void replay(std::span<const LogRecord> records, Observer& observer) {
  for (const LogRecord& r : records) {
    model::PlantState state;
    state.position() = r.truth.position_m;
    state.velocity() = r.truth.velocity_m_per_s;
    state.pressure1() = r.truth.pressure1_Pa;
    state.pressure2() = r.truth.pressure2_Pa;
    state.spool_position() = r.truth.spool_position_m;
    state.spool_velocity() = r.truth.spool_velocity_m_per_s;
    const control::Command command{r.command_V, static_cast<control::Fault>(r.controller_fault),
                                   r.saturated != 0};
    const sim::TickRecord tick{r.tick,
                               r.measurement.time_s,
                               state,
                               r.truth.acceleration_m_per_s2,
                               r.reference,
                               r.measurement,
                               command,
                               r.applied_V,
                               sim::ForceSample{r.truth.external_force_N,
                                                r.truth.external_force_rate_N_per_s}};
    observer.on_tick(tick, std::span<const double>(r.signals.data(), r.signal_count));
  }
}

}  // namespace hydrosteer::rt
