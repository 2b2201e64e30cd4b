#include "hydrosteer/rt/log_convert.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/model/plant_state.hpp"
#include "hydrosteer/rt/supervisor.hpp"

namespace hydrosteer::rt {

sim::TraceRecorder to_trace(std::span<const LogRecord> records,
                            std::span<const std::string_view> signal_names) {
  sim::TraceRecorder trace(static_cast<std::int64_t>(records.size()), signal_names);
  replay(records, trace);
  return trace;
}

std::string rt_trace_csv(std::span<const LogRecord> records, double period_s) {
  std::string out =
      "tick,time_s,due_ns,wake_ns,end_ns,wakeup_latency_ns,tet_ns,controller_ns,written_V,"
      "supervisor_state,supervisor_reasons,read_flags,write_flags,stale_ticks,active_faults,"
      "packets_sent,packets_received,packets_rejected,packets_lost,round_trip_ns\n";
  out.reserve(out.size() + records.size() * 120);
  for (const LogRecord& r : records) {
    const std::uint64_t rejected = r.link.rejected_authentication + r.link.rejected_replay +
                                   r.link.rejected_reorder + r.link.rejected_malformed;
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                   r.tick, static_cast<double>(r.tick) * period_s, r.due_ns, r.wake_ns, r.end_ns,
                   r.wake_ns - r.due_ns, r.end_ns - r.wake_ns, r.controller_ns, r.written_V,
                   r.supervisor_state, r.supervisor_reasons, r.read_flags, r.write_flags,
                   r.stale_ticks, r.active_faults, r.link.sent, r.link.received, rejected,
                   r.link.lost, r.link.round_trip_ns);
  }
  return out;
}

namespace {

nlohmann::json percentiles_json(const Percentiles& p) {
  return {{"p50", p.p50_us}, {"p99", p.p99_us}, {"p999", p.p999_us}, {"max", p.max_us},
          {"count", p.count}};
}

std::string reasons_list(std::uint32_t bits) {
  std::string out;
  for (int i = 0; i < kFaultReasonCount; ++i) {
    if ((bits & (1u << i)) == 0) continue;
    if (!out.empty()) out += ',';
    out += reason_name(1u << i);  // appended in place (GCC 12 -Wrestrict misfires on a + b)
  }
  return out.empty() ? "none" : out;
}

std::string fault_name(std::span<const FaultSpec> faults, std::uint32_t index) {
  return index < faults.size() ? faults[index].name : fmt::format("#{}", index);
}

}  // namespace

std::string rt_stats_json(const RunDescription& run, const LoopResult& loop,
                          const RunStatistics& stats, std::span<const LogEvent> events,
                          std::span<const GainChange> gains) {
  using nlohmann::json;
  json doc;
  doc["format"] = "hydrosteer-rt-stats-1";
  doc["version"] = run.version;
  doc["git_commit"] = run.git_commit;
  doc["backend"] = run.backend;
  doc["controller"] = run.controller;
  doc["period_s"] = run.period_s;
  doc["ticks"] = loop.ticks_run;
  doc["ticks_planned"] = run.ticks_planned;
  doc["overruns"] = loop.overruns;
  doc["skipped_ticks"] = loop.skipped_ticks;
  doc["dropped_samples"] = loop.dropped_samples;
  doc["stale_ticks"] = loop.stale_ticks;
  doc["loop_cpu_fraction"] = loop.wall_time_ns > 0 ? static_cast<double>(loop.cpu_time_ns) /
                                                          static_cast<double>(loop.wall_time_ns)
                                                    : 0.0;
  doc["overrun_policy"] = std::string(policy_name(run.overrun_policy));
  doc["log_records_lost"] = loop.records_lost;
  doc["log_events_lost"] = loop.events_lost;
  doc["records_written"] = stats.records_written;
  doc["wakeup_latency_us"] = percentiles_json(stats.wakeup_latency);
  doc["period_jitter_us"] = percentiles_json(stats.period_jitter);
  doc["tet_us"] = percentiles_json(stats.tet);
  doc["controller_tet_us"] = percentiles_json(stats.controller_tet);
  json options = json::array();
  for (const auto& o : run.realtime.options) {
    options.push_back({{"option", o.option}, {"requested", o.requested}, {"granted", o.granted},
                       {"detail", o.detail}});
  }
  doc["realtime_options"] = options;
  const LinkCounters& l = stats.link;
  doc["packets"] = {{"sent", l.sent},
                    {"received", l.received},
                    {"lost", l.lost},
                    {"late", l.late},
                    {"stale_reads", l.stale_reads},
                    {"rejected",
                     {{"authentication", l.rejected_authentication},
                      {"replay", l.rejected_replay},
                      {"reorder", l.rejected_reorder},
                      {"malformed", l.rejected_malformed}}}};
  json injected = json::array();
  for (const auto& f : run.faults) {
    injected.push_back({{"name", f.name},
                        {"kind", std::string(fault_kind_name(f.kind))},
                        {"start_s", f.start_s},
                        {"duration_s", f.duration_s}});
  }
  json history = json::array();
  for (const LogEvent& e : events) {
    json entry{{"tick", e.tick}, {"time_s", static_cast<double>(e.tick) * run.period_s}};
    switch (e.kind) {
      case EventKind::kFaultLatched:
        entry["event"] = "fault_latched";
        entry["reason"] = std::string(reason_name(e.code));
        break;
      case EventKind::kFaultCleared: entry["event"] = "fault_cleared"; break;
      case EventKind::kFaultInjected:
        entry["event"] = "fault_injected";
        entry["fault"] = fault_name(run.faults, e.code);
        break;
      case EventKind::kFaultInjectionEnded:
        entry["event"] = "fault_injection_ended";
        entry["fault"] = fault_name(run.faults, e.code);
        break;
      default: continue;  // gains and stops are reported below
    }
    history.push_back(entry);
  }
  doc["faults"] = {{"injected", injected},
                   {"supervisor",
                    {{"state", std::string(state_name(loop.supervisor_state))},
                     {"reasons_seen", reasons_list(loop.supervisor_reasons)},
                     {"history", history}}}};
  json gain_list = json::array();
  for (const auto& g : gains) {
    gain_list.push_back(
        {{"sequence", g.sequence}, {"type", g.type}, {"outcome", g.outcome}, {"tick", g.tick}});
  }
  doc["gain_changes"] = gain_list;
  doc["stop"] = {{"reason", std::string(stop_reason_name(loop.stop_reason))},
                 {"last_tick", loop.last_tick}};
  return doc.dump(2) + "\n";
}

}  // namespace hydrosteer::rt
