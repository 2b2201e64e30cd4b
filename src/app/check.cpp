#include "hydrosteer/app/check.hpp"

#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/sim/assembly.hpp"

namespace hydrosteer::app {

namespace {

constexpr double kLitresPerMinutePerCubicMetrePerSecond = 60.0e3;

}  // namespace

CheckResult check(const CheckRequest& request) {
  CheckResult result;
  sim::LoadedInputs inputs;
  sim::Scenario scenario =
      io::resolve_scenario(request.config.empty() ? "nominal" : request.config,
                           request.overrides, &inputs, &result.positions);
  result.horizon_s = scenario.simulation.duration_s;
  // The paper's printed reference unless the command line set one.
  bool reference_set = false;
  for (const auto& o : request.overrides) {
    reference_set = reference_set || o.key.starts_with("reference");
  }
  const bool paper_reference = request.config.empty() && !reference_set;
  if (paper_reference) scenario.reference = analysis::kPaperPrintedReference;
  try {
    const sim::Assembly assembly(scenario, inputs);
    result.what = paper_reference
                      ? "built-in paper rig (Ji & Liu 2021 Table 1, corrected) with the paper's "
                        "reference r = 0.1 sin(2 pi t) m (0.1 m, 1 Hz)"
                      : fmt::format("scenario '{}' from {}", scenario.name,
                                    request.config.empty() ? "the built-in nominal"
                                                           : request.config);
    for (const auto& o : request.overrides) result.what += ", " + o.origin;
    result.report = analysis::assess_scenario(assembly);  // what `simulate` warns with
    if (!request.config.empty() || !request.overrides.empty()) {
      result.budget = analysis::scenario_budget(assembly);
    }
  } catch (const std::invalid_argument& e) {
    throw assembly_refusal(scenario, result.positions, e.what());  // settings the assembly rejects
  }
  result.code = result.report.feasible ? ExitCode::kOk : ExitCode::kRunFailed;
  return result;
}

std::string check_text(const CheckResult& result) {
  const auto& r = result.report;
  const auto& p = r.plant;
  const auto& d = r.reference;
  constexpr double lpm = kLitresPerMinutePerCubicMetrePerSecond;
  std::string text = fmt::format("Feasibility check: {}\n\n", result.what);
  text += "Plant capability\n";
  text += fmt::format("  rated flow (full opening, 7 MPa valve drop)  {:10.4g} L/min\n",
                      p.rated_flow_m3_per_s * lpm);
  text += fmt::format("  no-load flow (full opening, supply)          {:10.4g} L/min\n",
                      p.no_load_flow_m3_per_s * lpm);
  text += fmt::format("  max no-load velocity                         {:10.4g} m/s\n",
                      p.max_no_load_velocity_m_per_s);
  text += fmt::format("  stall force (p_s - p_r) A                    {:10.4g} kN\n",
                      p.max_force_N * 1e-3);
  text += fmt::format("  hydraulic natural frequency                  {:10.4g} rad/s ({:.4g} Hz)\n",
                      p.hydraulic_natural_frequency_rad_per_s,
                      p.hydraulic_natural_frequency_rad_per_s / (2.0 * std::numbers::pi));
  text += fmt::format("  hydraulic damping ratio                      {:10.4g}\n",
                      p.hydraulic_damping_ratio);
  text += fmt::format("  largest 1 Hz sine amplitude                  {:10.4g} mm\n",
                      p.max_amplitude_at_1Hz_m * 1e3);
  text += fmt::format("  dead volume per chamber at its end stop      {:10.4g} cm^3\n",
                      p.dead_volume_m3 * 1e6);
  text += fmt::format("\nReference demand over {:g} s\n", result.horizon_s);
  text += fmt::format("  peak position                                {:10.4g} mm\n",
                      d.peak_position_m * 1e3);
  text += fmt::format("  peak velocity                                {:10.4g} m/s\n",
                      d.peak_velocity_m_per_s);
  text += fmt::format("  peak acceleration                            {:10.4g} m/s^2\n",
                      d.peak_acceleration_m_per_s2);
  text += fmt::format("  peak required flow                           {:10.4g} L/min\n",
                      d.peak_required_flow_m3_per_s * lpm);
  text += fmt::format("  peak required load pressure                  {:10.4g} MPa\n",
                      d.peak_required_load_pressure_Pa * 1e-6);
  text += fmt::format("  valve utilisation (> 1: cannot follow)       {:10.4g}\n",
                      d.valve_utilisation);
  text += fmt::format("  stroke utilisation (> 1: leaves the stroke)  {:10.4g}\n",
                      d.stroke_utilisation);
  text += "\nFindings\n";
  for (const auto& line : r.findings) text += "  - " + line + "\n";
  if (r.feasible) {
    text += "\nConclusion: FEASIBLE: the actuator can follow this reference.\n";
  } else if (!r.integration_stable) {
    text += "\nConclusion: INFEASIBLE: the plant step is too long for the plant's stiffest "
            "mode (see the failed findings above); a run would diverge.\n";
  } else {
    text += "\nConclusion: INFEASIBLE: the actuator cannot follow this reference (see the "
            "failed findings above); a run would show a tracking error set by the valve, "
            "not by the controller.\n";
  }
  if (result.budget) {
    text += "\nRun budget (simulate, traced run)\n" +
            describe_budget(*result.budget, &result.positions);
  }
  return text;
}

}  // namespace hydrosteer::app
