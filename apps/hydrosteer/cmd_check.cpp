// `hydrosteer check`: is the reference feasible for the plant? Plant capability
// (model::assess_plant) and the reference's demand (analysis::assess), before any run.
// Sub-subcommands (e.g. `check gains`) are registered by their own files.
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/scenario_runner.hpp"

namespace hydrosteer::cli {

namespace {

/// The paper's test reference (Section 4): r = 0.1 sin(2 pi t) m.
constexpr sim::SineReference kPaperReference{0.1, 1.0, 0.0, 0.0};
constexpr double kLitresPerMinutePerCubicMetrePerSecond = 60.0e3;

std::string render(const analysis::FeasibilityReport& r, const std::string& what,
                   double horizon_s) {
  const auto& p = r.plant;
  const auto& d = r.reference;
  std::string text = fmt::format("Feasibility check: {}\n\n", what);
  text += "Plant capability\n";
  text += fmt::format("  rated flow (full opening, 7 MPa valve drop)  {:10.4g} L/min\n",
                      p.rated_flow_m3_per_s * kLitresPerMinutePerCubicMetrePerSecond);
  text += fmt::format("  no-load flow (full opening, supply)          {:10.4g} L/min\n",
                      p.no_load_flow_m3_per_s * kLitresPerMinutePerCubicMetrePerSecond);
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
  text += fmt::format("\nReference demand over {:g} s\n", horizon_s);
  text += fmt::format("  peak position                                {:10.4g} mm\n",
                      d.peak_position_m * 1e3);
  text += fmt::format("  peak velocity                                {:10.4g} m/s\n",
                      d.peak_velocity_m_per_s);
  text += fmt::format("  peak acceleration                            {:10.4g} m/s^2\n",
                      d.peak_acceleration_m_per_s2);
  text += fmt::format("  peak required flow                           {:10.4g} L/min\n",
                      d.peak_required_flow_m3_per_s * kLitresPerMinutePerCubicMetrePerSecond);
  text += fmt::format("  peak required load pressure                  {:10.4g} MPa\n",
                      d.peak_required_load_pressure_Pa * 1e-6);
  text += fmt::format("  valve utilisation (> 1: cannot follow)       {:10.4g}\n",
                      d.valve_utilisation);
  text += fmt::format("  stroke utilisation (> 1: leaves the stroke)  {:10.4g}\n",
                      d.stroke_utilisation);
  text += "\nFindings\n";
  for (const auto& line : r.findings) text += "  - " + line + "\n";
  text += r.feasible
              ? "\nConclusion: FEASIBLE: the actuator can follow this reference.\n"
              : "\nConclusion: INFEASIBLE: the actuator cannot follow this reference (see the "
                "failed findings above); a run would show a tracking error set by the valve, "
                "not by the controller.\n";
  return text;
}

}  // namespace

void register_check(CLI::App& app) {
  auto config = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Feasibility of a reference for the plant, before any run: plant capability (valve "
      "flow, speed, force, hydraulic natural frequency, 1 Hz amplitude limit, stroke) and the "
      "reference's peak demands. Without --config: the built-in paper rig and the paper's "
      "0.1 m, 1 Hz sine reference.");
  add_scenario_options(*cmd, *config, *sets);  // checks its plant, reference and disturbance
  cmd->require_subcommand(0, 1);
  cmd->footer(kExitCodeHelp);
  cmd->callback([cmd, config, sets] {
    if (!cmd->get_subcommands().empty()) return;  // a sub-subcommand (e.g. gains) ran instead
    std::string text;
    bool feasible = false;
    try {
      sim::LoadedInputs inputs;
      io::KeyPositions where("nominal");
      const auto overrides = parse_overrides(*sets);
      sim::Scenario scenario = io::resolve_scenario(config->empty() ? "nominal" : *config,
                                                    overrides, &inputs, &where);
      const double horizon = scenario.simulation.duration_s;
      // The paper's printed reference unless the command line set one.
      bool reference_set = false;
      for (const auto& o : overrides) reference_set = reference_set || o.key.starts_with("reference");
      if (config->empty() && !reference_set) scenario.reference = kPaperReference;
      const sim::Assembly assembly(scenario, inputs);
      std::string what =
          config->empty() && !reference_set
              ? "built-in paper rig (Ji & Liu 2021 Table 1, corrected) with the paper's "
                "reference r = 0.1 sin(2 pi t) m (0.1 m, 1 Hz)"
              : fmt::format("scenario '{}' from {}", scenario.name,
                            config->empty() ? "the built-in nominal" : *config);
      for (const auto& o : overrides) what += ", " + o.origin;
      // The same assessment `simulate` warns with (app::preflight).
      const auto report = analysis::assess_scenario(assembly);
      feasible = report.feasible;
      text = render(report, what, horizon);
      if (!config->empty() || !overrides.empty()) {
        text += "\nRun budget (simulate, traced run)\n" +
                app::describe_budget(analysis::scenario_budget(assembly), &where);
      }
    } catch (const io::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    }
    std::cout << text;
    finish(feasible ? kExitOk : kExitRunFailed);
  });
}

}  // namespace hydrosteer::cli
