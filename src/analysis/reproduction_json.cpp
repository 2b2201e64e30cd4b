// The reproduction as one JSON document, and the tuned-gains file format.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "gains_json.hpp"
#include "hydrosteer/analysis/paper_results.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/control/stability_certificate.hpp"
#include "hydrosteer/model/fields_json.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::analysis {
namespace {

using nlohmann::json;

/// JSON has no NaN or infinity: they become null.
json number(double x) { return std::isfinite(x) ? json(x) : json(); }

/// Every row of Describe<TrackingMetrics>, by its key (model/fields_json.hpp).
json metrics_json(const TrackingMetrics& m) { return fields_to_json<json>(m); }

json feasibility_json(const FeasibilityReport& f) {
  return json{{"feasible", f.feasible},
              {"findings", f.findings},
              {"peak_position_m", number(f.reference.peak_position_m)},
              {"peak_velocity_m_per_s", number(f.reference.peak_velocity_m_per_s)},
              {"valve_utilisation", number(f.reference.valve_utilisation)},
              {"stroke_utilisation", number(f.reference.stroke_utilisation)},
              {"max_amplitude_at_1Hz_m", number(f.plant.max_amplitude_at_1Hz_m)},
              {"max_no_load_velocity_m_per_s", number(f.plant.max_no_load_velocity_m_per_s)},
              {"hydraulic_natural_frequency_rad_per_s",
               number(f.plant.hydraulic_natural_frequency_rad_per_s)},
              {"max_force_N", number(f.plant.max_force_N)}};
}

/// The certificate object of a run: the same GainCertificate `check gains` prints.
json certificate_json(const GainCertificate& g) {
  json lines = json::array();
  for (const auto& l : g.lines) {
    lines.push_back({{"condition", l.condition},
                     {"verdict", std::string(to_string(l.verdict))},
                     {"detail", l.detail},
                     {"assumption", l.assumption}});
  }
  const SampledLoopAnalysis& a = g.sampled;
  json points = json::array();
  for (const auto& p : a.points) {
    points.push_back({{"time_s", number(p.time_s)},
                      {"spectral_radius", number(p.spectral_radius)},
                      {"gain_margin_upper_dB", number(p.gain_margin_upper_dB)},
                      {"gain_margin_lower_dB", number(p.gain_margin_lower_dB)},
                      {"delay_margin_periods", p.delay_margin_periods},
                      {"command_saturated", p.command_saturated}});
  }
  const auto verdict_of = [&](std::string_view prefix) {
    for (const auto& l : g.lines) {
      if (l.condition.rfind(prefix, 0) == 0) return std::string(to_string(l.verdict));
    }
    return std::string(to_string(Verdict::kNotChecked));
  };
  json out = {{"result", std::string(to_string(g.result))},
              {"lines", lines},
              {"disturbance_rate_bound_m_per_s4",
               g.disturbance_rate_bound_m_per_s4 ? number(*g.disturbance_rate_bound_m_per_s4)
                                                 : json()},
              {"rho_origin", g.rho_origin},
              {"sampled_loop",
               {{"analysed", a.analysed},
                {"not_analysed_reason", a.not_analysed_reason},
                {"control_period_s", number(a.control_period_s)},
                {"sensor_delay_periods", a.sensor_delay_periods},
                {"actuator_delay_periods", a.actuator_delay_periods},
                {"worst_spectral_radius", number(a.worst_spectral_radius)},
                {"worst_time_s", number(a.worst_time_s)},
                {"spectral_radius_verdict", verdict_of("spectral radius")},
                {"min_gain_margin_upper_dB", number(a.min_gain_margin_upper_dB)},
                {"max_gain_margin_lower_dB", number(a.max_gain_margin_lower_dB)},
                {"gain_margin_beyond_scan", std::isinf(a.min_gain_margin_upper_dB)},
                {"gain_margin_verdict", verdict_of("gain margin")},
                {"min_delay_margin_periods", a.min_delay_margin_periods},
                {"delay_margin_verdict", verdict_of("delay margin")},
                {"unstable_points", a.unstable_points},
                {"saturated_points", a.saturated_points},
                {"held_switching", a.held_switching},
                {"points", points}}}};
  if (g.lyapunov) {
    const control::StabilityCertificate& c = *g.lyapunov;
    out["eigenvalues"] = {number(c.eigenvalues[0]), number(c.eigenvalues[1]),
                          number(c.eigenvalues[2])};
    out["positive_definite"] = c.positive_definite;
    out["condition30"] = number(c.condition30);
    out["condition30_holds"] = c.condition30_holds;
    out["observer_error_bound_m_per_s3"] =
        g.disturbance_rate_bound_m_per_s4 ? number(c.observer.disturbance_error_m_per_s3) : json();
    out["switching_gain_verdict"] = verdict_of("switching gain");
    out["max_covered_disturbance_rate_m_per_s4"] =
        number(c.observer.max_covered_disturbance_rate_m_per_s4);
  }
  if (g.ultimate) {
    const control::UltimateBound& u = *g.ultimate;
    out["ultimate_bound"] = {{"sliding_error_bound_m_per_s2", number(u.sliding_error_bound_m_per_s2)},
                             {"disturbance_error_bound_m_per_s3", number(u.disturbance_error_bound_m_per_s3)},
                             {"in_linear_zone", u.in_linear_zone},
                             {"surface_bound_m_per_s2", number(u.surface_bound_m_per_s2)},
                             {"position_error_bound_m", number(u.position_error_bound_m)}};
  }
  return out;
}

/// Mean, standard deviation (n - 1; 0 for one value), min and max of `values` over the runs
/// that completed; null when none did.
json spread_json(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  if (v.empty()) return json{{"n", 0}, {"mean", json()}, {"std", json()}, {"min", json()},
                             {"max", json()}};
  double sum = 0.0;
  for (double x : v) sum += x;
  const double mean = sum / static_cast<double>(v.size());
  double squares = 0.0;
  for (double x : v) squares += (x - mean) * (x - mean);
  const double sd = v.size() > 1 ? std::sqrt(squares / static_cast<double>(v.size() - 1)) : 0.0;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return json{{"n", v.size()}, {"mean", mean}, {"std", sd}, {"min", *lo}, {"max", *hi}};
}

/// The per-seed runs of one cell and their spread, for the reported metrics.
json realistic_runs_json(const std::vector<RealisticRun>& runs) {
  json per_seed = json::array();
  std::vector<double> peak, rmse, nrmse, increment;
  for (const auto& run : runs) {
    const bool ok = run.status == sim::RunStatus::kCompleted;
    per_seed.push_back({{"seed", run.seed},
                        {"status", sim::to_string(run.status)},
                        {"health", ok ? to_string(run_health(run.metrics)) : "failed"},
                        {"after_transient", metrics_json(run.metrics)}});
    peak.push_back(ok ? run.metrics.peak_abs_error_m : std::nan(""));
    rmse.push_back(ok ? run.metrics.rmse_m : std::nan(""));
    nrmse.push_back(ok ? run.metrics.nrmse : std::nan(""));
    increment.push_back(ok ? run.metrics.command_increment_rms_V : std::nan(""));
  }
  const auto failed = static_cast<std::size_t>(std::count_if(
      runs.begin(), runs.end(),
      [](const RealisticRun& r) { return r.status != sim::RunStatus::kCompleted; }));
  return json{{"runs", per_seed},
              {"failed_runs", failed},
              {"peak_abs_error_m", spread_json(peak)},
              {"rmse_m", spread_json(rmse)},
              {"nrmse", spread_json(nrmse)},
              {"command_increment_rms_V", spread_json(increment)}};
}

json tuned_json(const RealisticTuned& t) {
  json space = json::array();
  for (const auto& d : t.space) {
    space.push_back(
        {{"key", d.key}, {"lower", d.lower}, {"upper", d.upper}, {"log_scale", d.log_scale}});
  }
  json history = json::array();
  for (double x : t.tuned.search.cost_history) history.push_back(number(x));
  return {{"label", t.label},
          {"type", detail::config_to_json(t.tuned.gains)["type"]},
          {"gains", detail::config_to_json(t.tuned.gains)},
          {"held", t.held},
          {"searched", space},
          {"budget", t.budget},
          {"evaluations", t.tuned.search.evaluations},
          {"start_cost_m", number(t.tuned.start_cost)},
          {"best_cost_m", number(t.tuned.search.best_cost)},
          {"cost_history_m", history}};
}

json uncertainty_json(const Reproduction& r) {
  const UncertaintyComparison& c = *r.uncertainty;
  json controllers = json::array();
  for (std::size_t i = 0; i < c.controllers.size(); ++i) {
    const UncertainSummary& s = c.summaries[i];
    const UncertainRun& worst = c.runs[i][s.worst_run];
    json worst_rig;
    for (const auto& [key, value] : c.rigs[worst.rig].parameters) worst_rig[key] = value;
    json entry = tuned_json(c.tuned[i]);
    entry["ours"] = c.controllers[i].ours;
    entry["model_parameters_used"] = c.controllers[i].uses;
    entry["heldout"] = {
        {"median_rmse_m", number(s.median_rmse_m)},
        {"p95_rmse_m", number(s.p95_rmse_m)},
        {"max_rmse_m", number(s.max_rmse_m)},
        {"median_increment_rms_V", number(s.median_increment_rms_V)},
        {"failed_runs", s.failed_runs},
        {"unhealthy_runs", s.unhealthy_runs},
        {"worst",
         {{"rig", worst.rig},
          {"sample", c.rigs[worst.rig].sample},
          {"seed", worst.seed},
          {"rmse_m", number(worst.metrics.rmse_m)},
          {"status", sim::to_string(worst.status)},
          {"health", to_string(worst.health)},
          {"parameters", worst_rig},
          {"replay", i < r.uncertainty_worst_replays.size() ? json(r.uncertainty_worst_replays[i])
                                                            : json()}}}};
    // Every held-out run, compactly: rig, seed, RMSE, increment RMS, saturated fraction,
    // status and health (the ECDFs and the per-rig comparison read these).
    json runs = json::array();
    for (const UncertainRun& run : c.runs[i]) {
      runs.push_back({run.rig, run.seed, number(run.metrics.rmse_m),
                      number(run.metrics.command_increment_rms_V),
                      number(run.metrics.saturated_fraction), sim::to_string(run.status),
                      to_string(run.health)});
    }
    entry["runs"] = runs;
    controllers.push_back(std::move(entry));
  }
  json rigs = json::array();
  for (const UncertainRig& rig : c.rigs) {
    json values = json::array();
    for (const auto& kv : rig.parameters) values.push_back(number(kv.second));
    rigs.push_back(values);
  }
  const UncertaintyVerdict& v = c.verdict;
  json changes = json::array();
  for (const ChangeRow& row : r.uncertainty_changes) {
    json rmse = json::array(), saturated = json::array(), health = json::array();
    for (std::size_t k = 0; k < row.mean_rmse_m.size(); ++k) {
      rmse.push_back(number(row.mean_rmse_m[k]));
      saturated.push_back(number(row.max_saturated_fraction[k]));
      health.push_back(to_string(row.worst_health[k]));
    }
    changes.push_back({{"change", row.label},
                       {"mean_rmse_m", rmse},
                       {"max_saturated_fraction", saturated},
                       {"worst_health", health}});
  }
  const auto& st = c.settings;
  return json{{"settings",
               {{"evaluations_per_gain", st.evaluations_per_gain},
                {"budget_rule", "evaluations = evaluations_per_gain x number of searched gains"},
                {"search_seed", st.search_seed},
                {"tuning_runs", c.tuning_runs},
                {"tuning_sample", "the campaign file's own draws (common random numbers)"},
                {"heldout_rigs", c.rigs.size()},
                {"heldout_seeds", c.seeds},
                {"statistic", st.statistic == RobustStatistic::kMean  ? "mean"
                              : st.statistic == RobustStatistic::kMax ? "max"
                                                                      : "p95"},
                {"increment_limit_V", st.cost.increment_limit_V},
                {"transient_s", st.transient_s},
                {"health",
                 {{"oscillation_increment_V", kOscillationIncrement_V},
                  {"limit_cycle_saturated_fraction", kLimitCycleSaturatedFraction}}}}},
              {"parameter_keys", r.uncertainty_parameter_keys},
              {"rigs", rigs},
              {"controllers", controllers},
              {"verdict",
               {{"ours", c.controllers[v.ours].label},
                {"best_worst_case_baseline", c.controllers[v.best_worst_baseline].label},
                {"best_median_baseline", c.controllers[v.best_median_baseline].label},
                {"worst_case_ratio", number(v.worst_ratio)},
                {"worst_case_target", 0.5},
                {"median_ratio", number(v.median_ratio)},
                {"median_target", 1.0 / 3.0},
                {"max_rig_ratio", number(v.max_rig_ratio)},
                {"max_rig", v.max_rig},
                {"max_rig_target", 1.2},
                {"best_fraction", number(v.best_fraction)},
                {"best_fraction_target", 0.95},
                {"calm_fraction", number(v.calm_fraction)},
                {"calm_fraction_target", 1.0},
                {"failed_or_oscillating", v.failed_or_oscillating}}},
              {"one_change_at_a_time", changes}};
}

json realistic_json(const RealisticComparison& c) {
  const auto& st = c.settings;
  json controllers = json::array();
  for (const auto& t : c.controllers) controllers.push_back(tuned_json(t));
  json scenarios = json::array();
  for (std::size_t i = 0; i < c.scenarios.size(); ++i) {
    json per_controller = json::array();
    for (const auto& cell : c.cells) {
      if (cell.scenario != i) continue;
      per_controller.push_back({{"controller", c.controllers[cell.controller].label},
                                {"noisy", realistic_runs_json(cell.noisy)},
                                {"noise_free", realistic_runs_json(cell.noise_free)}});
    }
    scenarios.push_back({{"name", c.scenarios[i].name},
                         {"section", std::string(paper_section(kPaperExperiments[i]))},
                         {"description", c.scenarios[i].description},
                         {"tuned_on", kPaperExperiments[i] != PaperExperiment::kPrototype},
                         {"controllers", per_controller}});
  }
  return json{
      {"settings",
       {{"evaluations_per_gain", st.evaluations_per_gain},
        {"budget_rule", "evaluations = evaluations_per_gain x number of searched gains"},
        {"search_seed", st.search_seed},
        {"tuning_seeds", st.tuning_seeds},
        {"fresh_seeds", st.fresh_seeds},
        {"seed_meaning", "a seed sets the sensors' noise seed and 4.2.3's random-force seed"},
        {"tuning_scenarios", "the realistic 4.2.1, 4.2.2 and 4.2.3 together, every tuning seed"},
        {"statistic", st.statistic == RobustStatistic::kMean  ? "mean"
                      : st.statistic == RobustStatistic::kMax ? "max"
                                                              : "p95"},
        {"increment_limit_V", st.cost.increment_limit_V},
        {"increment_weight", st.cost.increment_weight},
        {"saturation_weight", st.cost.saturation_weight},
        {"chattering_weight", st.cost.chattering_weight},
        {"cost_definition",
         "per run: RMSE after the transient x (1 + saturation_weight x saturated fraction + "
         "increment_weight x max(0, command-increment RMS / increment_limit - 1)); the "
         "statistic over the tuning runs"},
        {"transient_s", st.transient_s},
        {"duration_s", st.duration_s},
        {"spread", "std is the sample standard deviation over the fresh seeds (n - 1)"}}},
      {"controllers", controllers},
      {"scenarios", scenarios}};
}

}  // namespace

std::string tracking_metrics_json(const TrackingMetrics& metrics) {
  return metrics_json(metrics).dump();
}

std::string reproduction_json(const Reproduction& r,
                              const std::function<std::string(const ScenarioRun&)>& trace_stem) {
  json doc;
  doc["version"] = std::string(hydrosteer::version());
  doc["git_commit"] = std::string(hydrosteer::git_commit());
  doc["settings"] = json{{"tuning_evaluations", r.settings.tuning.evaluations},
                         {"tuning_seed", r.settings.tuning.seed},
                         {"exploration_fraction", r.settings.tuning.exploration_fraction},
                         {"transient_s", r.settings.transient_s},
                         {"quick", r.settings.quick},
                         {"gains_given", r.settings.given_gains.has_value()},
                         {"cost", {{"chattering_weight", kChatteringWeight},
                                   {"smooth_command_variation_V_per_s",
                                    kSmoothCommandVariation_V_per_s},
                                   {"saturation_weight", kSaturationWeight},
                                   {"failed_run_cost_m", kFailedRunCost_m}}}};
  // The paper's numbers.
  json table2 = json::array();
  json table3 = json::array();
  for (std::size_t c = 0; c < kPaperControllers.size(); ++c) {
    json row = {{"controller", std::string(label(kPaperControllers[c]))}};
    json cells = json::array();
    for (const auto& cell : kPaperTable2[c]) {
      cells.push_back({{"peak_abs_error_m", cell.peak_m}, {"rmse_m", cell.rmse_m}});
    }
    row["scenarios"] = cells;
    table2.push_back(row);
    table3.push_back({{"controller", std::string(label(kPaperControllers[c]))},
                      {"max_signal_m", kPaperTable3[c].max_signal_m},
                      {"rmse_m", kPaperTable3[c].rmse_m},
                      {"nrmse", kPaperTable3[c].nrmse}});
  }
  doc["paper"] = json{{"table2", table2}, {"table3", table3}};

  json scenarios = json::array();
  for (std::size_t i = 0; i < r.experiments.size(); ++i) {
    const auto& s = r.experiments[i].scenario();
    scenarios.push_back({{"name", s.name},
                         {"section", std::string(paper_section(kPaperExperiments[i]))},
                         {"description", s.description},
                         {"duration_s", s.simulation.duration_s},
                         {"control_period_s", s.simulation.control_period_s},
                         {"true_mass_kg", s.plant.load.mass_kg},
                         {"design_mass_kg", r.experiments[i].design_plant().load.mass_kg},
                         {"feasibility", feasibility_json(r.feasibility[i])}});
  }
  doc["scenarios"] = scenarios;
  doc["paper_reference_feasibility"] = feasibility_json(r.paper_reference_feasibility);

  json controllers = json::array();
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const auto& c = r.controllers[i];
    json entry = {{"label", c.label},
                  {"gains_source", c.gains_source},
                  {"gains", detail::config_to_json(c.config)}};
    if (c.gains_source == "tuned" && i < r.tuning.size()) {
      const auto& t = r.tuning[i];
      entry["tuning"] = {{"evaluations", t.search.evaluations},
                         {"start_cost_m", number(t.start_cost)},
                         {"best_cost_m", number(t.search.best_cost)},
                         {"cost_history_m", t.search.cost_history}};
      json space = json::array();
      for (const auto& d : search_space(c.config)) {
        space.push_back({{"key", d.key}, {"lower", d.lower}, {"upper", d.upper},
                         {"log_scale", d.log_scale}});
      }
      entry["tuning"]["space"] = space;
    }
    controllers.push_back(entry);
  }
  doc["controllers"] = controllers;

  json runs = json::array();
  for (const auto& run : r.runs) {
    const auto& c = r.controllers[run.controller];
    json settling = json::object();
    for (const auto& [name, t] : run.settling_s) settling[name] = number(t);
    json entry = {{"scenario", r.experiments[run.scenario].scenario().name},
                  {"scenario_index", run.scenario},
                  {"controller", c.label},
                  {"gains_source", c.gains_source},
                  {"status", sim::to_string(run.outcome.result.status)},
                  {"stop_time_s", number(run.outcome.result.stop_time_s)},
                  {"whole_run", metrics_json(run.outcome.metrics.whole_run)},
                  {"after_transient", metrics_json(run.outcome.metrics.after_transient)},
                  {"settling_s", settling},
                  {"observer_error_rms_m_per_s3", number(run.observer_error_rms_m_per_s3)},
                  {"disturbance_rate_bound_m_per_s4",
                   number(run.disturbance_rate_bound_m_per_s4)},
                  {"trace", trace_stem(run)}};
    if (run.certificate) {
      entry["certificate"] = certificate_json(*run.certificate);
      if (const auto* g = std::get_if<control::AbsmcDoGains>(&c.config)) {
        entry["certificate"]["switching_gain_m_per_s3"] = number(g->switching_gain_m_per_s3);
      }
    }
    runs.push_back(entry);
  }
  doc["runs"] = runs;

  // Sensitivity table and each variant's distance from Table 2.
  json effects = json::array();
  for (std::size_t e = 0; e < r.effect_names.size(); ++e) {
    std::vector<double> simulated;
    std::vector<double> paper;
    json cells = json::array();
    for (const auto& s : r.sensitivity) {
      if (s.effect != e) continue;
      cells.push_back({{"scenario", r.experiments[s.scenario].scenario().name},
                       {"controller", std::string(label(kPaperControllers[s.controller]))},
                       {"status", sim::to_string(s.status)},
                       {"peak_abs_error_m", number(s.metrics.peak_abs_error_m)},
                       {"rmse_m", number(s.metrics.rmse_m)},
                       {"command_total_variation_V_per_s",
                        number(s.metrics.command_total_variation_V_per_s)}});
      const bool ok = s.status == sim::RunStatus::kCompleted;
      simulated.push_back(ok ? s.metrics.peak_abs_error_m : std::nan(""));
      simulated.push_back(ok ? s.metrics.rmse_m : std::nan(""));
      paper.push_back(kPaperTable2[s.controller][s.scenario].peak_m);
      paper.push_back(kPaperTable2[s.controller][s.scenario].rmse_m);
    }
    effects.push_back({{"key", r.effect_names[e]},
                       {"description", r.effect_descriptions[e]},
                       {"distance_to_table2", number(log_ratio_distance(simulated, paper))},
                       {"cells", cells}});
  }
  // The main comparison's own distance (tuned gains, scenarios as shipped).
  std::vector<double> simulated;
  std::vector<double> paper;
  for (const auto& run : r.runs) {
    if (run.scenario >= 3 || run.controller >= 3) continue;
    const bool ok = run.outcome.result.ok();
    simulated.push_back(ok ? run.outcome.metrics.after_transient.peak_abs_error_m : std::nan(""));
    simulated.push_back(ok ? run.outcome.metrics.after_transient.rmse_m : std::nan(""));
    paper.push_back(kPaperTable2[run.controller][run.scenario].peak_m);
    paper.push_back(kPaperTable2[run.controller][run.scenario].rmse_m);
  }
  doc["sensitivity"] = {{"effects", effects},
                        {"main_distance_to_table2", number(log_ratio_distance(simulated, paper))},
                        {"distance_definition",
                         "root mean square of ln(simulated / paper) over the 18 peak and RMSE "
                         "cells of Table 2 (after the transient window); a failed run counts as ln(1000)"}};
  if (r.realistic) doc["realistic"] = realistic_json(*r.realistic);
  if (r.uncertainty) doc["uncertainty"] = uncertainty_json(r);
  if (!r.frequency_responses.empty()) {
    json sweeps = json::array();
    for (const auto& f : r.frequency_responses) {
      sweeps.push_back({{"rig", f.rig},
                        {"scenario", f.scenario},
                        {"controller", f.controller},
                        {"gains_source", f.gains_source},
                        {"closed_loop", json::parse(frequency_response_json(f.closed_loop, f.scenario))},
                        {"disturbance", json::parse(frequency_response_json(f.disturbance, f.scenario))}});
    }
    doc["frequency_response"] = {
        {"tracking_amplitude_fraction", kReportTrackingAmplitude},
        {"force_amplitude_fraction", kReportForceAmplitude},
        {"definition",
         "stepped sines on the nonlinear simulation, noise off (docs/frequency-response.md); "
         "tracking: true position per reference, compliance: displacement in the force's "
         "direction per external force; amplitudes as fractions of the half stroke and of the "
         "stall force"},
        {"sweeps", std::move(sweeps)}};
  }
  return doc.dump(1);
}

std::string gains_json(const std::vector<control::ControllerConfig>& gains) {
  json doc;
  doc["controllers"] = json::array();
  for (const auto& g : gains) doc["controllers"].push_back(detail::config_to_json(g));
  return doc.dump(2) + "\n";
}

}  // namespace hydrosteer::analysis
