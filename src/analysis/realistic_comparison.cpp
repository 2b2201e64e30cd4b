#include "hydrosteer/analysis/realistic_comparison.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <utility>

#include "hydrosteer/analysis/batch.hpp"

namespace hydrosteer::analysis {

namespace {
/// ARC-LESO's defaults describe this rig (one period of latency at the sensors, the 150 rad/s
/// spool); what it reads from the measured pressures is switched on here: the oil column's
/// compliance, the transducers' offset, the supply pressure, the Coulomb friction and the
/// anticipated load-pressure rate (control/arc_leso.hpp); the observer's poles are split 20:1
/// (the sample taken nearly as the position, a slow disturbance estimate); the loop starts 3
/// times wider and narrows over 2 s (the acquisition phase).
control::ArcLesoGains arc_leso_for_the_realistic_rig() {
  control::ArcLesoGains g;
  g.compliance_gain = 1.0;
  g.pressure_offset_bandwidth_rad_per_s = 1.0;
  g.supply_estimate_bandwidth_rad_per_s = 1.0;
  g.friction_adaptation_bandwidth_rad_per_s = 3.0;
  g.friction_smoothing_velocity_m_per_s = 0.002;
  g.anticipated_pressure_rate_weight = 1.0;
  g.observer_pole_ratio = 20.0;
  g.acquisition_gain_ratio = 3.0;
  g.acquisition_time_s = 2.0;
  return g;
}
}  // namespace

std::vector<RealisticController> realistic_controllers() {
  const std::vector<std::string> feedforward{"velocity_feedforward_V_s_per_m",
                                             "acceleration_feedforward_V_s2_per_m",
                                             "predictor_latency_s"};
  const std::vector<std::string> predictor{"predictor_latency_s"};
  return {
      {"PID", control::PidGains{}, feedforward},
      {"PID+FF", control::PidGains{}, predictor},
      {"ABC", control::AbcGains{}, predictor},
      {"ABSMC-DO", control::AbsmcDoGains{}, predictor},
      {"ARC-LESO", arc_leso_for_the_realistic_rig(), {}},
  };
}

sim::Scenario with_seed(sim::Scenario scenario, std::uint64_t seed) {
  scenario.sensors.seed = seed;
  if (auto* force = std::get_if<sim::RandomForceSpec>(&scenario.disturbance.profile)) {
    force->seed = seed;
  }
  return scenario;
}

sim::Scenario without_noise(sim::Scenario scenario) {
  for (sim::ChannelParameters* channel : {&scenario.sensors.position, &scenario.sensors.pressure1,
                                          &scenario.sensors.pressure2}) {
    channel->noise_std = 0.0;
  }
  return scenario;
}

namespace {

void check(const RealisticSettings& settings) {
  if (settings.evaluations_per_gain < 1) {
    throw std::invalid_argument("realistic comparison: evaluations per gain must be >= 1");
  }
  if (settings.tuning_seeds.empty() || settings.fresh_seeds.empty()) {
    throw std::invalid_argument("realistic comparison: needs tuning seeds and fresh seeds");
  }
  for (const auto s : settings.fresh_seeds) {
    if (std::find(settings.tuning_seeds.begin(), settings.tuning_seeds.end(), s) !=
        settings.tuning_seeds.end()) {
      throw std::invalid_argument("realistic comparison: fresh seed " + std::to_string(s) +
                                  " is also a tuning seed (reported runs must be fresh)");
    }
  }
}

/// The realistic scenario as the comparison runs it (duration shortened for smoke tests).
sim::Scenario comparison_scenario(PaperExperiment e, const RealisticSettings& settings,
                                  const std::string& cutting_load_path) {
  sim::Scenario s = realistic_scenario(e, cutting_load_path);
  if (settings.duration_s != s.simulation.duration_s) {
    s.simulation.duration_s = settings.duration_s;
    // Rest on the reference's start (a multi-sine's scaling depends on the run's length).
    s.simulation.initial_position_m =
        sim::evaluate(sim::build_reference(s.reference, s.simulation.duration_s, {}), 0.0)
            .position_m;
  }
  return s;
}

}  // namespace

RealisticComparison compare_realistic(const RealisticSettings& settings,
                                      const sim::SampledForce& cutting_load,
                                      const std::string& cutting_load_path,
                                      const RealisticProgress& progress) {
  check(settings);
  RealisticComparison out;
  out.settings = settings;
  for (const PaperExperiment e : kPaperExperiments) {
    out.scenarios.push_back(comparison_scenario(e, settings, cutting_load_path));
  }
  LoadedInputs prototype_inputs;
  prototype_inputs.force = cutting_load;
  const auto inputs_of = [&](std::size_t scenario) {
    return kPaperExperiments[scenario] == PaperExperiment::kPrototype ? prototype_inputs
                                                                      : LoadedInputs{};
  };

  // The tuning set: the Table 2 experiments (4.2.1-4.2.3) together, each on every tuning seed.
  std::vector<Experiment> tuning_set;
  for (std::size_t i = 0; i < out.scenarios.size(); ++i) {
    if (kPaperExperiments[i] == PaperExperiment::kPrototype) continue;
    for (const auto seed : settings.tuning_seeds) {
      tuning_set.push_back(make_experiment(with_seed(out.scenarios[i], seed), inputs_of(i)));
    }
  }
  RunOptions options;
  options.transient_s = settings.transient_s;
  for (const auto& c : realistic_controllers()) {
    out.controllers.push_back(tune_by_protocol(c.label, c.start, c.held, settings, tuning_set,
                                               options, "realistic tuning ", progress));
  }

  // Every tuned controller on every realistic scenario, on the fresh seeds, noisy and noise-free.
  const std::size_t n_controllers = out.controllers.size();
  const std::size_t n_seeds = settings.fresh_seeds.size();
  const std::size_t per_cell = 2 * n_seeds;
  const std::size_t n_runs = out.scenarios.size() * n_controllers * per_cell;
  std::atomic<int> done{0};
  const auto runs = run_batch(
      n_runs, settings.search_seed, [](std::size_t i, SplitMix64&) { return i; },
      [&](std::size_t i) {
        const std::size_t cell = i / per_cell;
        const std::size_t scenario = cell / n_controllers;
        const std::size_t controller = cell % n_controllers;
        const bool noise_free = (i % per_cell) >= n_seeds;
        RealisticRun r;
        r.seed = settings.fresh_seeds[i % n_seeds];
        sim::Scenario s = with_seed(out.scenarios[scenario], r.seed);
        if (noise_free) s = without_noise(std::move(s));
        try {
          const RunOutcome o = run(make_experiment(s, inputs_of(scenario)),
                                   out.controllers[controller].tuned.gains, options);
          r.status = o.result.status;
          r.metrics = o.metrics.after_transient;
        } catch (const std::invalid_argument&) {
          r.status = sim::RunStatus::kIntegratorFailure;  // gains rejected
        }
        if (progress) progress("realistic runs", ++done, static_cast<int>(n_runs));
        return r;
      },
      BatchOptions{settings.threads});
  for (std::size_t cell = 0; cell < out.scenarios.size() * n_controllers; ++cell) {
    RealisticCell c;
    c.scenario = cell / n_controllers;
    c.controller = cell % n_controllers;
    for (std::size_t k = 0; k < per_cell; ++k) {
      (k < n_seeds ? c.noisy : c.noise_free).push_back(runs[cell * per_cell + k]);
    }
    out.cells.push_back(std::move(c));
  }
  return out;
}

}  // namespace hydrosteer::analysis
