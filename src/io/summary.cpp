#include "hydrosteer/io/summary.hpp"

#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "describe_json.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {

namespace {

nlohmann::json plant_json(const model::PlantParameters& p) {
  nlohmann::json plant;
  plant["fluid"] = detail::to_json(p.fluid);
  plant["cylinder"] = detail::to_json(p.cylinder);
  plant["load"] = detail::to_json(p.load);
  plant["valve"] = detail::to_json(p.valve);
  return plant;
}

nlohmann::json settings(const sim::Scenario& s) {
  const nlohmann::json plant = plant_json(s.plant);
  nlohmann::json sensors = detail::to_json(s.sensors);
  sensors["position"] = detail::to_json(s.sensors.position);
  sensors["pressure1"] = detail::to_json(s.sensors.pressure1);
  sensors["pressure2"] = detail::to_json(s.sensors.pressure2);
  nlohmann::json disturbance = detail::variant_to_json(s.disturbance.profile, "kind");
  disturbance.update(detail::to_json(s.disturbance));
  nlohmann::json out;
  out["plant"] = plant;
  out["sensors"] = sensors;
  out["actuator"] = detail::to_json(s.actuator);
  out["simulation"] = detail::to_json(s.simulation);
  out["reference"] = detail::variant_to_json(s.reference, "kind");
  out["disturbance"] = disturbance;
  if (s.open_loop) {
    out["open_loop"] = detail::variant_to_json(s.open_loop_input.voltage, "kind");
  } else {
    out["controller"] = detail::variant_to_json(s.controller, "type");
    // Always written: the plant the controller was designed on, stated or not.
    out["controller"]["design_plant"] = plant_json(sim::design_plant(s));
  }
  return out;
}

nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}

}  // namespace

std::string settings_json(const sim::Scenario& scenario) { return settings(scenario).dump(2); }

std::string summary_json(const sim::Scenario& scenario, const RunOutcome& outcome,
                         const Preflight* preflight) {
  const auto& r = outcome.result;
  const auto& x = r.final_state;
  const analysis::TrackingMetrics& metrics = outcome.metrics.whole_run;
  nlohmann::json out;
  out["format"] = "hydrosteer-summary-1";
  out["scenario"] = {{"name", scenario.name},
                     {"description", scenario.description},
                     {"open_loop", scenario.open_loop}};
  out["settings"] = settings(scenario);
  out["run"] = {{"status", sim::to_string(r.status)},
                {"ok", r.ok()},
                {"message", describe_end(r)},
                {"stop_time_s", r.stop_time_s},
                {"rows", outcome.trace ? outcome.trace->rows() : 0},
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
                        const RunOutcome& outcome, const Preflight* preflight) {
  const std::string text = summary_json(scenario, outcome, preflight);
  std::ofstream out(file, std::ios::binary);
  out << text;
  out.close();  // close reports a write that failed at the end (a full disk)
  if (!out) throw OutputError(fmt::format("cannot write {}", file.string()));
}

}  // namespace hydrosteer::io
