#include "hydrosteer/analysis/uncertainty_comparison.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <variant>

#include <fmt/format.h>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/control/measurement_predictor.hpp"

namespace hydrosteer::analysis {

namespace {

/// Linear interpolation between order statistics (numpy's default), of a sorted copy.
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double position = q * static_cast<double>(v.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, v.size() - 1);
  return v[below] + (position - static_cast<double>(below)) * (v[above] - v[below]);
}

/// A failed run's RMSE counts as the failed-run cost (1 m): worse than any run that ran.
double rmse_of(const UncertainRun& r) {
  return r.status == sim::RunStatus::kCompleted && std::isfinite(r.metrics.rmse_m)
             ? r.metrics.rmse_m
             : kFailedRunCost_m;
}

}  // namespace

std::vector<std::string> model_parameters_used(const control::ControllerConfig& config) {
  return std::visit(
      [](const auto& g) {
        using G = std::decay_t<decltype(g)>;
        std::vector<std::string> uses;
        if constexpr (std::is_same_v<G, control::ArcLesoGains>) {
          uses.push_back(
              fmt::format("latency: {} period(s) at the sensors, {:g} ms at the "
                          "actuator (its command path)",
                          g.latency_periods, g.actuator_latency_s * 1e3));
          uses.push_back(
              fmt::format("spool {:g} rad/s, damping {:g} (its model; the extra lag "
                          "adapts online)",
                          g.spool_bandwidth_rad_per_s, g.spool_damping_ratio));
          uses.push_back(
              "flow gain K_v, supply pressure, piston area, mass, damping (its flow "
              "source)");
          if (g.compliance_gain > 0.0) {
            uses.push_back(
                "chamber volumes and bulk modulus (the oil column's compliance, with "
                "the measured load pressure)");
          }
          if (g.pressure_offset_bandwidth_rad_per_s > 0.0) {
            uses.push_back(
                "no pressure offset: it is estimated online (measured minus the design "
                "model's desired load pressure, low-passed)");
          }
          if (g.supply_estimate_bandwidth_rad_per_s > 0.0) {
            uses.push_back(
                "no supply pressure: p1 + p2 - 2 p_r estimates it online (a matched, "
                "critically centred valve)");
          }
          if (g.friction_adaptation_bandwidth_rad_per_s > 0.0) {
            uses.push_back(
                "the design plant's Coulomb friction as the start of its online estimate");
          }
        } else if constexpr (requires { g.predictor_latency_s; }) {
          const control::PredictorSettings p = control::predictor_settings(g);
          if (p.active()) {
            uses.push_back(
                fmt::format("latency: {} period(s) at the sensors, {:g} ms at the "
                            "actuator (the measurement predictor)",
                            p.sample_age_periods, p.actuator_latency_s * 1e3));
            uses.push_back(p.spool_bandwidth_rad_per_s > 0.0
                               ? fmt::format("spool {:g} rad/s, damping {:g} (the predictor's "
                                             "model)",
                                             p.spool_bandwidth_rad_per_s, p.spool_damping_ratio)
                               : std::string("a static valve (the predictor's model)"));
            uses.push_back("flow gain K_v, supply pressure, piston area (the predictor)");
          } else {
            uses.push_back("no latency, no spool (the predictor is off)");
          }
          if constexpr (!std::is_same_v<G, control::PidGains>) {
            uses.push_back("the nominal plant of its third-order design model (eq. 8)");
          }
        } else {
          uses.push_back("none (a fixed gain)");
        }
        return uses;
      },
      config);
}

UncertaintyComparison compare_uncertain(const UncertaintySettings& settings,
                                        std::vector<UncertainController> controllers,
                                        std::span<const Experiment> tuning_sample,
                                        std::vector<UncertainRig> rigs,
                                        std::vector<std::uint64_t> seeds,
                                        const UncertaintyProgress& progress) {
  if (tuning_sample.empty() || rigs.empty() || seeds.empty()) {
    throw std::invalid_argument(
        "uncertainty comparison: needs a tuning sample, held-out rigs and seeds");
  }
  if (settings.evaluations_per_gain < 1) {
    throw std::invalid_argument("uncertainty comparison: evaluations per gain must be >= 1");
  }
  const auto ours = std::count_if(controllers.begin(), controllers.end(),
                                  [](const UncertainController& c) { return c.ours; });
  if (ours != 1 || controllers.size() < 2) {
    throw std::invalid_argument(
        "uncertainty comparison: needs exactly one controller marked ours and a baseline");
  }
  UncertaintyComparison out;
  out.settings = settings;
  out.tuning_runs = tuning_sample.size();
  out.controllers = std::move(controllers);
  out.rigs = std::move(rigs);
  out.seeds = std::move(seeds);

  RunOptions options;
  options.transient_s = settings.transient_s;
  for (const UncertainController& c : out.controllers) {
    out.tuned.push_back(tune_by_protocol(c.label, c.start, c.held, settings, tuning_sample, options,
                                         "U tuning ", progress));
  }

  const std::size_t n_controllers = out.controllers.size();
  const std::size_t per_controller = out.rigs.size() * out.seeds.size();
  const std::size_t n_runs = n_controllers * per_controller;
  std::atomic<int> done{0};
  const auto runs = run_batch(
      n_runs, settings.search_seed, [](std::size_t i, SplitMix64&) { return i; },
      [&](std::size_t i) {
        const std::size_t controller = i / per_controller;
        const std::size_t within = i % per_controller;
        UncertainRun r;
        r.rig = within / out.seeds.size();
        r.seed = out.seeds[within % out.seeds.size()];
        try {
          const Experiment experiment =
              make_experiment(with_seed(out.rigs[r.rig].scenario, r.seed));
          const RunOutcome o = run(experiment, out.tuned[controller].tuned.gains, options);
          r.status = o.result.status;
          r.metrics = o.metrics.after_transient;
          r.health = run_health(r.metrics);
        } catch (const std::invalid_argument&) {
          r.status = sim::RunStatus::kIntegratorFailure;  // gains the rig's design rejects
        }
        if (progress) progress("U held-out runs", ++done, static_cast<int>(n_runs));
        return r;
      },
      BatchOptions{settings.threads});
  out.runs.assign(n_controllers, {});
  for (std::size_t c = 0; c < n_controllers; ++c) {
    out.runs[c].assign(runs.begin() + static_cast<std::ptrdiff_t>(c * per_controller),
                       runs.begin() + static_cast<std::ptrdiff_t>((c + 1) * per_controller));
  }
  summarise(out);
  return out;
}

void summarise(UncertaintyComparison& out) {
  const std::size_t n_controllers = out.controllers.size();
  const std::size_t n_rigs = out.rigs.size();
  const std::size_t n_seeds = out.seeds.size();
  out.summaries.assign(n_controllers, {});
  // Per controller and rig: the mean over the seeds.
  std::vector<std::vector<double>> rig_rmse(n_controllers, std::vector<double>(n_rigs, 0.0));
  std::vector<std::vector<double>> rig_increment(n_controllers, std::vector<double>(n_rigs, 0.0));
  for (std::size_t c = 0; c < n_controllers; ++c) {
    UncertainSummary& s = out.summaries[c];
    std::vector<double> rmse, increment;
    for (std::size_t i = 0; i < out.runs[c].size(); ++i) {
      const UncertainRun& r = out.runs[c][i];
      rmse.push_back(rmse_of(r));
      increment.push_back(r.metrics.command_increment_rms_V);
      if (r.status != sim::RunStatus::kCompleted) {
        ++s.failed_runs;
      } else if (r.health != RunHealth::kHealthy) {
        ++s.unhealthy_runs;
      }
      rig_rmse[c][r.rig] += rmse.back() / static_cast<double>(n_seeds);
      rig_increment[c][r.rig] += r.metrics.command_increment_rms_V / static_cast<double>(n_seeds);
    }
    s.median_rmse_m = quantile(rmse, 0.5);
    s.p95_rmse_m = quantile(rmse, 0.95);
    const auto worst = std::max_element(rmse.begin(), rmse.end());
    s.max_rmse_m = *worst;
    s.worst_run = static_cast<std::size_t>(worst - rmse.begin());
    s.median_increment_rms_V = quantile(increment, 0.5);
  }
  UncertaintyVerdict& v = out.verdict;
  v = {};
  std::vector<std::size_t> baselines;
  for (std::size_t c = 0; c < n_controllers; ++c) {
    if (out.controllers[c].ours) {
      v.ours = c;
    } else {
      baselines.push_back(c);
    }
  }
  if (baselines.empty() || baselines.size() == n_controllers || n_rigs == 0) {
    throw std::invalid_argument(
        "uncertainty comparison: needs exactly one controller marked ours, a baseline and rigs");
  }
  const auto best_by = [&](auto key) {
    std::size_t best_index = baselines.front();
    for (const std::size_t b : baselines) {
      if (key(out.summaries[b]) < key(out.summaries[best_index])) best_index = b;
    }
    return best_index;
  };
  v.best_worst_baseline = best_by([](const UncertainSummary& s) { return s.max_rmse_m; });
  v.best_median_baseline = best_by([](const UncertainSummary& s) { return s.median_rmse_m; });
  const UncertainSummary& ours = out.summaries[v.ours];
  v.worst_ratio = ours.max_rmse_m / out.summaries[v.best_worst_baseline].max_rmse_m;
  v.median_ratio = ours.median_rmse_m / out.summaries[v.best_median_baseline].median_rmse_m;
  std::size_t best = 0, calm = 0;
  for (std::size_t r = 0; r < n_rigs; ++r) {
    double best_baseline = std::numeric_limits<double>::infinity();
    std::vector<double> increments;
    for (const std::size_t b : baselines) {
      best_baseline = std::min(best_baseline, rig_rmse[b][r]);
      increments.push_back(rig_increment[b][r]);
    }
    const double ratio = rig_rmse[v.ours][r] / best_baseline;
    if (ratio > v.max_rig_ratio) {
      v.max_rig_ratio = ratio;
      v.max_rig = r;
    }
    best += rig_rmse[v.ours][r] < best_baseline ? 1 : 0;
    calm += rig_increment[v.ours][r] <= quantile(increments, 0.5) ? 1 : 0;
  }
  v.best_fraction = static_cast<double>(best) / static_cast<double>(n_rigs);
  v.calm_fraction = static_cast<double>(calm) / static_cast<double>(n_rigs);
  v.failed_or_oscillating = ours.failed_runs + ours.unhealthy_runs;
}

// --- one change at a time ------------------------------------------------------------------

std::vector<RigChange> one_at_a_time_changes() {
  const auto all_channels = [](sim::Scenario& s, auto&& f) {
    for (sim::ChannelParameters* c :
         {&s.sensors.position, &s.sensors.pressure1, &s.sensors.pressure2})
      f(*c);
  };
  std::vector<RigChange> changes{
      {"none", [](sim::Scenario&) {}},
      {"pressure offsets 0 / 0",
       [](sim::Scenario& s) { s.sensors.pressure1.offset = s.sensors.pressure2.offset = 0.0; }},
      {"pressure offsets +75 / -75 kPa",
       [](sim::Scenario& s) {
         s.sensors.pressure1.offset = 75.0e3;
         s.sensors.pressure2.offset = -75.0e3;
       }},
  };
  for (const double w : {100.0, 200.0, 300.0}) {
    changes.push_back({fmt::format("spool {:g} rad/s", w),
                       [w](sim::Scenario& s) { s.plant.valve.natural_frequency_rad_per_s = w; }});
  }
  for (const double z : {0.5, 1.0}) {
    changes.push_back({fmt::format("spool damping {:g}", z),
                       [z](sim::Scenario& s) { s.plant.valve.damping_ratio = z; }});
  }
  for (const double periods : {0.0, 2.0}) {
    changes.push_back(
        {fmt::format("latency {:g} periods at the actuator", periods), [periods](sim::Scenario& s) {
           s.actuator.delay_s = periods * s.simulation.control_period_s;
         }});
  }
  changes.push_back(
      {"latency +1 period at the sensors (unobservable)", [all_channels](sim::Scenario& s) {
         all_channels(s, [](sim::ChannelParameters& c) { c.delay_samples += 1; });
       }});
  for (const double f : {0.0, 2.0}) {
    changes.push_back({fmt::format("friction x{:g}", f), [f](sim::Scenario& s) {
                         s.plant.load.coulomb_friction_N *= f;
                         s.plant.load.static_friction_N *= f;
                       }});
  }
  for (const double m : {80.0, 140.0}) {
    changes.push_back(
        {fmt::format("mass {:g} kg", m), [m](sim::Scenario& s) { s.plant.load.mass_kg = m; }});
  }
  for (const double b : {0.7, 1.3}) {
    changes.push_back({fmt::format("bulk modulus {:+g} %", std::round((b - 1.0) * 100.0)),
                       [b](sim::Scenario& s) { s.plant.fluid.bulk_modulus_Pa *= b; }});
  }
  changes.push_back(
      {"supply -10 %", [](sim::Scenario& s) { s.plant.fluid.supply_pressure_Pa *= 0.9; }});
  changes.push_back({"sensor noise x2", [all_channels](sim::Scenario& s) {
                       all_channels(s, [](sim::ChannelParameters& c) { c.noise_std *= 2.0; });
                     }});
  changes.push_back({"multisine 0.5-3 Hz, 20 mm", [](sim::Scenario& s) {
                       sim::MultiSineSpec m;
                       if (const auto* base = std::get_if<sim::MultiSineSpec>(&s.reference))
                         m = *base;
                       m.min_frequency_Hz = 0.5;
                       m.max_frequency_Hz = 3.0;
                       m.peak_amplitude_m = 0.02;
                       s.reference = m;
                       // Rest on the reference's start (the piston starts where it is).
                       s.simulation.initial_position_m =
                           sim::evaluate(
                               sim::build_reference(s.reference, s.simulation.duration_s, {}), 0.0)
                               .position_m;
                     }});
  return changes;
}

std::vector<ChangeRow> one_at_a_time(const sim::Scenario& base,
                                     std::span<const control::ControllerConfig> gains,
                                     std::span<const RigChange> changes,
                                     std::span<const std::uint64_t> seeds, double transient_s,
                                     int threads) {
  const std::size_t per_change = gains.size() * seeds.size();
  RunOptions options;
  options.transient_s = transient_s;
  struct Result {
    double rmse = 0.0, saturated = 0.0;
    RunHealth health = RunHealth::kHealthy;
  };
  const auto results = run_batch(
      changes.size() * per_change, 1, [](std::size_t i, SplitMix64&) { return i; },
      [&](std::size_t i) {
        const std::size_t change = i / per_change;
        const std::size_t controller = (i % per_change) / seeds.size();
        sim::Scenario s = base;
        changes[change].apply(s);
        s = with_seed(std::move(s), seeds[i % seeds.size()]);
        Result r;
        try {
          const RunOutcome o = run(make_experiment(s), gains[controller], options);
          const TrackingMetrics& m = o.metrics.after_transient;
          r.rmse = o.result.ok() && std::isfinite(m.rmse_m) ? m.rmse_m : kFailedRunCost_m;
          r.saturated = m.saturated_fraction;
          r.health = o.result.ok() ? run_health(m) : RunHealth::kSaturatedLimitCycle;
        } catch (const std::invalid_argument&) {
          r.rmse = kFailedRunCost_m;
        }
        return r;
      },
      BatchOptions{threads});
  std::vector<ChangeRow> rows;
  for (std::size_t change = 0; change < changes.size(); ++change) {
    ChangeRow row;
    row.label = changes[change].label;
    for (std::size_t c = 0; c < gains.size(); ++c) {
      double sum = 0.0, saturated = 0.0;
      RunHealth worst = RunHealth::kHealthy;
      for (std::size_t k = 0; k < seeds.size(); ++k) {
        const Result& r = results[change * per_change + c * seeds.size() + k];
        sum += r.rmse;
        saturated = std::max(saturated, r.saturated);
        if (static_cast<int>(r.health) > static_cast<int>(worst)) worst = r.health;
      }
      row.mean_rmse_m.push_back(sum / static_cast<double>(seeds.size()));
      row.max_saturated_fraction.push_back(saturated);
      row.worst_health.push_back(worst);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace hydrosteer::analysis
