#include "hydrosteer/io/summary.hpp"

#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "describe_json.hpp"
#include "scenario_writer.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/analysis/step_response.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::io {

namespace {

struct JsonEmitter {
  using Table = nlohmann::json;
  // Always written: e.g. the plant the controller was designed on, stated or not.
  static constexpr bool kEffectiveOptionals = true;
  static Table table() { return nlohmann::json::object(); }
  template <class S>
  static Table fields(const S& object) {
    return detail::to_json(object);
  }
  template <class V>
  static Table choice(const V& variant, std::string_view selector) {
    return detail::variant_to_json(variant, selector);
  }
  static void merge(Table& into, Table&& from) { into.update(from); }
  static void put(Table& into, std::string_view name, Table&& sub) {
    into[std::string(name)] = std::move(sub);
  }
};

nlohmann::json settings(const sim::Scenario& s) {
  return detail::write_scenario<JsonEmitter>(s);
}

nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}

/// The step-response metrics of a smooth-step reference's run (analysis/step_response.hpp), from
/// the true position of the trace; null for any other reference or without a trace (and then
/// not written: the summaries of other references keep their bytes).
nlohmann::json step_response(const sim::Scenario& scenario, const analysis::RunOutcome& outcome) {
  const auto* step = std::get_if<sim::SmoothStepReference>(&scenario.reference);
  if (step == nullptr || scenario.open_loop || !outcome.trace || outcome.trace->rows() == 0) {
    return nullptr;
  }
  const analysis::StepSpec spec = analysis::step_spec(*step, outcome.result.stop_time_s);
  const analysis::StepMetrics m = analysis::step_metrics(
      outcome.trace->column("time_s"), outcome.trace->column("position_m"), spec);
  nlohmann::json out = {{"reference", {{"start_s", spec.start_s},
                                       {"initial_m", spec.initial_m},
                                       {"final_m", spec.final_m}}},
                        {"final_window_s", spec.final_window_s},
                        {"settling_band", spec.settling_band},
                        {"settled", m.settled}};
  for (const auto& [name, field] : analysis::kStepMetricFields) {
    out[std::string(name)] = finite_or_null(m.*field);
  }
  return out;
}

}  // namespace

std::string describe_end(const sim::RunResult& r) {
  if (r.ok()) return fmt::format("completed at t = {:g} s", r.stop_time_s);
  const auto& x = r.final_state;
  return fmt::format(
      "run stopped at t = {:g} s: {}; state: position {:g} m, velocity {:g} m/s, p1 {:g} Pa, "
      "p2 {:g} Pa, spool {:g} m, spool velocity {:g} m/s (the trace up to then is kept)",
      r.stop_time_s, sim::to_string(r.status), x.position(), x.velocity(), x.pressure1(),
      x.pressure2(), x.spool_position(), x.spool_velocity());
}

std::string settings_json(const sim::Scenario& scenario) { return settings(scenario).dump(2); }

std::vector<std::string> run_warnings(const analysis::RunOutcome& outcome, const analysis::Preflight* preflight,
                                      bool include_feasibility) {
  std::vector<std::string> warnings;
  if (include_feasibility && preflight != nullptr && preflight->assessed &&
      !preflight->feasibility.feasible) {
    std::string text = "the reference is INFEASIBLE for this plant (`hydrosteer check`): ";
    bool first = true;
    for (const auto& line : preflight->feasibility.findings) {
      if (line.rfind("FAIL", 0) != 0) continue;
      text += (first ? "" : "; ") + line;
      first = false;
    }
    warnings.push_back(text);
  }
  const sim::RunResult& r = outcome.result;
  if (!r.ok()) warnings.push_back("the run failed: " + describe_end(r));
  const double saturated = outcome.metrics.whole_run.saturated_fraction;
  if (std::isfinite(saturated) && saturated > kSaturationWarningFraction) {
    warnings.push_back(fmt::format(
        "the command was saturated during {:.1f} % of the run (more than {:g} %): the valve's "
        "limit, not the controller, set the tracking",
        100.0 * saturated, 100.0 * kSaturationWarningFraction));
  }
  return warnings;
}

std::int64_t run_rows(const analysis::RunOutcome& outcome) noexcept {
  return outcome.trace ? static_cast<std::int64_t>(outcome.trace->rows())
                       : outcome.metrics.whole_run.samples;
}

std::string summary_json(const sim::Scenario& scenario, const analysis::RunOutcome& outcome,
                         const analysis::Preflight* preflight) {
  const auto& r = outcome.result;
  const auto& x = r.final_state;
  const analysis::TrackingMetrics& metrics = outcome.metrics.whole_run;
  nlohmann::json out;
  out["format"] = "hydrosteer-summary-1";
  out["version"] = std::string(hydrosteer::version());
  out["git_commit"] = std::string(hydrosteer::git_commit());
  out["scenario"] = {{"name", scenario.name},
                     {"description", scenario.description},
                     {"open_loop", scenario.open_loop}};
  out["settings"] = settings(scenario);
  out["run"] = {
      {"status", sim::to_string(r.status)},
      {"ok", r.ok()},
      // A completed run's health (analysis::run_health): oscillating or a saturated
      // limit cycle is said here, not hidden behind "completed".
      {"health", r.ok() ? analysis::to_string(analysis::run_health(outcome.metrics.after_transient))
                        : "failed"},
      {"message", describe_end(r)},
      {"stop_time_s", r.stop_time_s},
      {"rows", run_rows(outcome)},
      {"controller", outcome.controller_name}};
  out["final_state"] = {{"position_m", finite_or_null(x.position())},
                        {"velocity_m_per_s", finite_or_null(x.velocity())},
                        {"pressure1_Pa", finite_or_null(x.pressure1())},
                        {"pressure2_Pa", finite_or_null(x.pressure2())},
                        {"spool_position_m", finite_or_null(x.spool_position())},
                        {"spool_velocity_m_per_s", finite_or_null(x.spool_velocity())}};
  out["metrics"] = {{"peak_abs_tracking_error_m", finite_or_null(metrics.peak_abs_error_m)},
                    {"rms_tracking_error_m", finite_or_null(metrics.rmse_m)},
                    {"peak_abs_command_V", finite_or_null(metrics.peak_abs_command_V)},
                    {"rms_command_V", finite_or_null(metrics.rms_command_V)}};
  out["metrics_windows"] = {
      {"transient_s", outcome.metrics.transient_s},
      {"whole_run",
       nlohmann::json::parse(analysis::tracking_metrics_json(outcome.metrics.whole_run))},
      {"after_transient",
       nlohmann::json::parse(analysis::tracking_metrics_json(outcome.metrics.after_transient))}};
  if (nlohmann::json step = step_response(scenario, outcome); !step.is_null()) {
    out["step_response"] = std::move(step);
  }
  out["warnings"] = run_warnings(outcome, preflight);
  if (preflight != nullptr) {
    out["feasibility"] = {{"assessed", preflight->assessed},
                          {"feasible", !preflight->assessed || preflight->feasibility.feasible},
                          {"findings", preflight->feasibility.findings}};
    const auto& b = preflight->budget;
    out["budget"] = {{"trace_rows", b.run.trace_rows},
                     {"trace_columns", b.run.trace_columns},
                     {"trace_bytes", b.run.trace_bytes},
                     {"trace_memory_budget_bytes", b.run.max_trace_bytes},
                     {"estimated_run_time_s", b.estimated_seconds}};
  }
  return out.dump(2) + "\n";
}

void write_summary_json(const std::filesystem::path& file, const sim::Scenario& scenario,
                        const analysis::RunOutcome& outcome, const analysis::Preflight* preflight) {
  const std::string text = summary_json(scenario, outcome, preflight);
  std::ofstream out(file, std::ios::binary);
  out << text;
  out.close();  // close reports a write that failed at the end (a full disk)
  if (!out) throw OutputError(fmt::format("cannot write {}", file.string()));
}

}  // namespace hydrosteer::io
