#include "hydrosteer/analysis/reproduction.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <variant>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/control/any_controller.hpp"

namespace hydrosteer::analysis {
namespace {

/// Length of the quick (smoke-test) runs: long enough that the 4.2.3 force is switched on.
constexpr double kQuickDuration_s = 2.0;
/// The quick realistic comparison's budget rule: the protocol runs end to end, the result is
/// not meant to be tuned.
constexpr int kQuickEvaluationsPerGain = 2;

void set_state_acquisition(control::ControllerConfig& config, control::StateAcquisition mode) {
  std::visit(
      [&](auto& g) {
        if constexpr (requires { g.state_acquisition; }) g.state_acquisition = mode;
      },
      config);
}

/// The rig's way of getting velocity and acceleration: each controller's default state
/// acquisition (an estimator on position and pressures; see control/state_estimator.hpp).
void set_default_state_acquisition(control::ControllerConfig& config) {
  std::visit(
      [&](auto& g) {
        using G = std::decay_t<decltype(g)>;
        if constexpr (requires { g.state_acquisition; }) g.state_acquisition = G{}.state_acquisition;
      },
      config);
}

}  // namespace

std::vector<EstimateSettling> estimate_settling(const sim::Assembly& experiment,
                                                const control::ControllerConfig& config) {
  if (!std::holds_alternative<control::AbcGains>(config)) return {};
  const control::AnyController any = experiment.controller(config);
  const auto& abc = std::get<control::Abc>(any);
  const auto judged = [](std::string signal, const control::ProjectionBox& box) {
    SettlingSpec spec;
    spec.absolute_band = kEstimateBoxBandFraction * (box.upper - box.lower);
    return EstimateSettling{std::move(signal), spec};
  };
  return {judged("theta2_estimate_per_s2", abc.theta2_box()),
          judged("theta3_estimate_per_s", abc.theta3_box()),
          judged("disturbance_estimate_m_per_s3", abc.disturbance_box()),
          judged("input_gain_ratio_estimate", abc.input_gain_box())};
}

bool certified_in_report(const control::ControllerConfig& config) noexcept {
  return std::holds_alternative<control::AbsmcDoGains>(config);
}

std::string controller_label(const control::ControllerConfig& config) {
  return std::visit(
      [](const auto& g) -> std::string {
        using G = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<G, control::PidGains>) return "PID";
        else if constexpr (std::is_same_v<G, control::AbcGains>) return "ABC";
        else if constexpr (std::is_same_v<G, control::AbsmcDoGains>) return "ABSMC-DO";
        else if constexpr (std::is_same_v<G, control::ArcLesoGains>)
          return "ARC-LESO";
        else return "P";
      },
      config);
}

std::vector<ComparedController> paper_gains() {
  control::PidGains pid;
  pid.proportional_V_per_m = 0.0005;
  pid.integral_V_per_m_s = 0.04;
  pid.derivative_V_s_per_m = 1.5;
  return {{"PID", "paper", pid},
          {"ABC", "paper", control::AbcGains{}},
          {"ABSMC-DO", "paper", control::AbsmcDoGains{}}};
}

std::vector<ComparedController> tuning_starts() {
  return {{"PID", "tuned", control::PidGains{}},
          {"ABC", "tuned", control::AbcGains{}},
          {"ABSMC-DO", "tuned", control::AbsmcDoGains{}}};
}

void idealise(sim::Scenario& s, control::ControllerConfig& config) {
  s.sensors.ideal = true;
  set_state_acquisition(config, control::StateAcquisition::kIdeal);
  s.plant.valve.dynamics = model::ValveDynamics::kStatic;
  s.plant.load.coulomb_friction_N = 0.0;
  s.plant.load.static_friction_N = 0.0;
  s.plant.load.stiffness_N_per_m = 0.0;
  s.actuator.dac_bits = 0;
  s.simulation.control_period_s = kPaperControlPeriod_s;
}

std::vector<RigEffect> rig_effects() {
  return {
      {"sensors",
       "position and pressure A/D (16 bit) and noise (30 um; 33 kPa, 1 sigma) as in Section 4.1",
       [](sim::Scenario& s, control::ControllerConfig&) { s.sensors.ideal = false; }},
      {"state_estimation",
       "velocity and acceleration estimated from position and pressures (each controller's "
       "default estimator) instead of the true state",
       [](sim::Scenario&, control::ControllerConfig& c) {
         set_default_state_acquisition(c);
       }},
      {"valve_dynamics", "servo-valve spool as a second-order lag, 150 rad/s (Table 1), damping 0.7",
       [](sim::Scenario& s, control::ControllerConfig&) {
         s.plant.valve.dynamics = model::ValveDynamics::kSecondOrder;
       }},
      {"friction", "seal friction: Coulomb 300 N, breakaway 450 N (about 0.6 % of stall force)",
       [](sim::Scenario& s, control::ControllerConfig&) {
         s.plant.load.coulomb_friction_N = kRealisticCoulombFriction_N;
         s.plant.load.static_friction_N = kRealisticStaticFriction_N;
       }},
      {"load_stiffness", "elastic load of 2e5 N/m (6 kN at 30 mm) that the design model omits",
       [](sim::Scenario& s, control::ControllerConfig&) {
         s.plant.load.stiffness_N_per_m = 2.0e5;
       }},
      {"dac", "12-bit D/A on the valve command (PCI-6126 class, 4.9 mV steps on +-10 V)",
       [](sim::Scenario& s, control::ControllerConfig&) { s.actuator.dac_bits = 12; }},
      {"control_rate", "500 Hz control instead of 1 kHz (gains unchanged)",
       [](sim::Scenario& s, control::ControllerConfig&) {
         s.simulation.control_period_s = 2.0e-3;
       }},
  };
}

FrequencyResponseRequest report_sweep_request(ResponseKind what, bool quick, int threads) {
  FrequencyResponseRequest q;
  q.what = what;
  q.amplitudes = {what == ResponseKind::kDisturbance ? kReportForceAmplitude
                                                     : kReportTrackingAmplitude};
  q.from_Hz = 0.5;
  q.to_Hz = what == ResponseKind::kDisturbance ? 200.0 : 100.0;  // past the 122 Hz resonance
  q.points = quick ? 8 : 30;
  q.refine_crossings = !quick;
  // A point that has not settled after 8 blocks (noise-free: a limit cycle, adaptation still
  // moving, a quantisation floor) is flagged rather than run to 20: it halves the report's
  // sweeps (measured for the 16 sweeps with default gains: 28.2 s of CPU with 40 points and 20
  // blocks, 11.4 s with 30 and 8).
  q.stepped.max_blocks = 8;
  q.threads = threads;
  return q;
}

namespace {

/// The report's sweeps (see FrequencyResponseSweep), in table order: the paper's rig, then the
/// realistic one.
std::vector<FrequencyResponseSweep> frequency_response_sweeps(const Reproduction& r,
                                                              const sim::Scenario& paper_rig,
                                                              const ReproductionProgress& progress) {
  struct Entry {
    std::string rig, controller, source;
    sim::Scenario scenario;
    control::ControllerConfig config;
  };
  std::vector<Entry> entries;
  for (const auto& c : r.controllers) {
    if (c.gains_source == "tuned") entries.push_back({"paper", c.label, "tuned", paper_rig, c.config});
  }
  control::ArcLesoGains arc;  // not tuned on this rig: its model set for it
  arc.spool_bandwidth_rad_per_s = 0.0;  // static valve (eq. 3)
  arc.latency_periods = 0;
  entries.push_back({"paper", "ARC-LESO", "defaults, static valve and no latency", paper_rig, arc});
  if (r.realistic) {
    for (const auto& c : r.realistic->controllers) {
      if (c.label == "PID+FF") continue;  // PID with feedforward: the report's four are enough
      entries.push_back({"realistic", c.label, "tuned (realistic protocol)",
                         r.realistic->scenarios.front(), c.tuned.gains});
    }
  }
  std::vector<FrequencyResponseSweep> out;
  const bool quick = r.settings.quick;
  int done = 0;
  for (const auto& e : entries) {
    FrequencyResponseSweep sweep{e.rig, e.scenario.name, e.controller, e.source, {}, {}};
    sim::Scenario s = e.scenario;
    s.controller = e.config;
    const Experiment x = make_experiment(s);
    for (const ResponseKind what : {ResponseKind::kClosedLoop, ResponseKind::kDisturbance}) {
      FrequencyResponseRequest q = report_sweep_request(what, quick, r.settings.threads);
      q.label = e.controller;
      (what == ResponseKind::kClosedLoop ? sweep.closed_loop : sweep.disturbance) =
          measure_frequency_response(x, nullptr, q);
      if (progress) progress("frequency responses", ++done, static_cast<int>(2 * entries.size()));
    }
    out.push_back(std::move(sweep));
  }
  return out;
}

}  // namespace

Reproduction reproduce(const ReproductionSettings& settings, const ReproductionInputs& inputs,
                       const ReproductionProgress& progress) {
  Reproduction out;
  out.settings = settings;
  const BatchOptions batch{settings.threads};
  RunOptions metrics_only;
  metrics_only.transient_s = settings.transient_s;

  // Experiments and the feasibility of their references.
  std::vector<sim::Scenario> scenarios;
  for (const PaperExperiment e : kPaperExperiments) {
    sim::Scenario s = paper_scenario(e, inputs.cutting_load_path);
    if (settings.quick) s.simulation.duration_s = kQuickDuration_s;
    LoadedInputs loaded;
    if (e == PaperExperiment::kPrototype) loaded.force = inputs.cutting_load;
    // Rest on the reference's start (a multi-sine's scaling depends on the run's length).
    s.simulation.initial_position_m =
        sim::evaluate(sim::build_reference(s.reference, s.simulation.duration_s, {}), 0.0).position_m;
    out.experiments.push_back(make_experiment(s, loaded));
    const Experiment& x = out.experiments.back();
    out.feasibility.push_back(
        assess(s.plant, x.reference(), x.disturbance(), s.simulation.duration_s));
    scenarios.push_back(std::move(s));
  }
  out.paper_reference_feasibility =
      assess(paper_nominal_plant(), kPaperPrintedReference, sim::Disturbance{},
             kPaperDuration_s);

  // Tuning: the same budget and seed for every controller, on the nominal experiment only.
  const auto starts = tuning_starts();
  if (settings.given_gains) {
    if (settings.given_gains->size() != starts.size()) {
      throw std::invalid_argument("--gains: expected one PID, one ABC and one ABSMC-DO entry");
    }
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const auto& g = (*settings.given_gains)[i];
      if (controller_label(g) != starts[i].label) {
        throw std::invalid_argument("--gains: entry " + std::to_string(i + 1) + " must be " +
                                    starts[i].label + ", found " + controller_label(g));
      }
      out.controllers.push_back({starts[i].label, "tuned", g});
    }
  } else {
    out.tuning = run_batch(
        starts.size(), settings.tuning.seed,
        [](std::size_t i, SplitMix64&) { return i; },
        [&](std::size_t i) {
          const std::string stage = "tuning " + starts[i].label;
          TuningProgress report;
          if (progress) report = [&](int done, int total, double) { progress(stage, done, total); };
          return tune(out.experiments[0], starts[i].config, settings.tuning, metrics_only, report);
        },
        batch);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      out.controllers.push_back({starts[i].label, "tuned", out.tuning[i].gains});
    }
  }
  for (auto& c : paper_gains()) out.controllers.push_back(std::move(c));

  // Every controller on every experiment, traced.
  const std::size_t n_controllers = out.controllers.size();
  const std::size_t n_runs = out.experiments.size() * n_controllers;
  RunOptions traced = metrics_only;
  traced.record_trace = true;
  std::atomic<int> runs_done{0};
  out.runs = run_batch(
      n_runs, settings.tuning.seed, [](std::size_t i, SplitMix64&) { return i; },
      [&](std::size_t i) {
        ScenarioRun r;
        r.scenario = i / n_controllers;
        r.controller = i % n_controllers;
        const auto& config = out.controllers[r.controller].config;
        const Experiment& x = out.experiments[r.scenario];
        try {
          r.outcome = run(x, config, traced);
        } catch (const std::invalid_argument&) {
          r.outcome.result.status = sim::RunStatus::kIntegratorFailure;  // gains rejected
        }
        if (certified_in_report(config)) {
          try {
            r.certificate = certify_gains(x, config, out.controllers[r.controller].gains_source);
          } catch (const std::invalid_argument&) {
            // gains rejected: the run above failed for the same reason and says so
          }
        }
        if (r.outcome.trace) {
          const auto& trace = *r.outcome.trace;
          const auto time = trace.column("time_s");
          const auto& d = r.outcome.compound_disturbance_m_per_s3;
          if (std::holds_alternative<control::AbsmcDoGains>(config)) {
            // The observer tracks a moving D: what settles is its error z2 - D, judged against
            // a band of 5 % of D's range.
            const auto z2 = trace.column("controller_z2_m_per_s3");
            std::vector<double> error(d.size());
            for (std::size_t k = 0; k < d.size(); ++k) error[k] = z2[k] - d[k];
            const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
            SettlingSpec spec;
            spec.relative_band = 0.0;
            spec.absolute_band = d.empty() ? 0.0 : 0.05 * (*hi - *lo);
            r.settling_s.emplace_back("observer_error_z2_minus_D", settling_time(time, error, spec));
          } else {
            for (const auto& [name, spec] : estimate_settling(x, config)) {
              r.settling_s.emplace_back(
                  name, settling_time(time, trace.column("controller_" + name), spec));
            }
          }
          r.disturbance_rate_bound_m_per_s4 =
              disturbance_rate_bound(d, x.scenario().simulation.control_period_s);
          r.observer_error_rms_m_per_s3 = std::numeric_limits<double>::quiet_NaN();
          if (std::holds_alternative<control::AbsmcDoGains>(config)) {
            const auto z2 = trace.column("controller_z2_m_per_s3");
            double sum = 0.0;
            std::size_t n = 0;
            for (std::size_t k = 0; k < trace.rows(); ++k) {
              if (time[k] < settings.transient_s) continue;
              sum += (z2[k] - d[k]) * (z2[k] - d[k]);
              ++n;
            }
            if (n > 0) r.observer_error_rms_m_per_s3 = std::sqrt(sum / static_cast<double>(n));
          }
        }
        if (progress) progress("runs", ++runs_done, static_cast<int>(n_runs));  // display only
        return r;
      },
      batch);

  // Sensitivity: the ideal baseline, each effect alone, all together; tuned gains; Table 2's
  // three experiments.
  const auto effects = rig_effects();
  out.effect_names.push_back("ideal");
  out.effect_descriptions.push_back("every effect below switched off (the paper's model)");
  for (const auto& e : effects) {
    out.effect_names.push_back(e.key);
    out.effect_descriptions.push_back(e.description);
  }
  out.effect_names.push_back("all");
  out.effect_descriptions.push_back("all seven effects together");
  const std::size_t n_effects = out.effect_names.size();
  constexpr std::size_t kTable2Scenarios = 3;
  constexpr std::size_t kTable2Controllers = 3;
  const std::size_t n_sensitivity = n_effects * kTable2Scenarios * kTable2Controllers;
  std::atomic<int> sensitivity_done{0};
  out.sensitivity = run_batch(
      n_sensitivity, settings.tuning.seed, [](std::size_t i, SplitMix64&) { return i; },
      [&](std::size_t i) {
        SensitivityRun r;
        r.effect = i / (kTable2Scenarios * kTable2Controllers);
        r.scenario = (i / kTable2Controllers) % kTable2Scenarios;
        r.controller = i % kTable2Controllers;
        sim::Scenario s = scenarios[r.scenario];
        control::ControllerConfig config = out.controllers[r.controller].config;
        // The effects change the true plant only: the controllers keep the design plant the
        // experiment states (the nominal plant in all four).
        s.design_plant = sim::design_plant(s);
        idealise(s, config);
        if (r.effect >= 1 && r.effect <= effects.size()) {
          effects[r.effect - 1].apply(s, config);
        } else if (r.effect == effects.size() + 1) {
          for (const auto& e : effects) e.apply(s, config);
        }
        try {
          const Experiment x = make_experiment(s);
          const RunOutcome o = run(x, config, metrics_only);
          r.status = o.result.status;
          r.metrics = o.metrics.after_transient;
        } catch (const std::invalid_argument&) {
          r.status = sim::RunStatus::kIntegratorFailure;
        }
        if (progress) progress("sensitivity", ++sensitivity_done, static_cast<int>(n_sensitivity));
        return r;
      },
      batch);

  if (settings.realistic) {
    RealisticSettings realistic = *settings.realistic;
    realistic.threads = settings.threads;
    realistic.transient_s = settings.transient_s;
    if (settings.quick) {
      realistic.duration_s = kQuickDuration_s;
      realistic.evaluations_per_gain = kQuickEvaluationsPerGain;
      // At most the first of each (an empty list stays empty, for compare_realistic to refuse).
      realistic.tuning_seeds.resize(std::min<std::size_t>(1, realistic.tuning_seeds.size()));
      realistic.fresh_seeds.resize(std::min<std::size_t>(1, realistic.fresh_seeds.size()));
    }
    out.realistic = compare_realistic(realistic, inputs.cutting_load, inputs.cutting_load_path,
                                      progress);
  }
  if (settings.frequency_response) {
    out.frequency_responses = frequency_response_sweeps(out, scenarios.front(), progress);
  }
  return out;
}

}  // namespace hydrosteer::analysis
