#include "hydrosteer/analysis/experiment.hpp"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"

namespace hydrosteer::analysis {

sim::Reference build_reference(const sim::ReferenceSpec& spec, double horizon_s,
                               const std::optional<sim::SampledReference>& loaded) {
  return std::visit(
      [&](const auto& s) -> sim::Reference {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, sim::MultiSineSpec>) {
          return sim::MultiSineReference::make(s.peak_amplitude_m, s.min_frequency_Hz,
                                               s.max_frequency_Hz, s.components, s.seed,
                                               horizon_s);
        } else if constexpr (std::is_same_v<T, sim::CsvReferenceSpec>) {
          if (!loaded) {
            throw std::invalid_argument("reference '" + s.path +
                                        "' is a CSV file: its samples must be loaded first");
          }
          return *loaded;
        } else {
          return s;  // analytic kinds are their own spec
        }
      },
      spec);
}

sim::Disturbance build_disturbance(const sim::DisturbanceSpec& spec, double horizon_s,
                                   const std::optional<sim::SampledForce>& loaded) {
  sim::Disturbance disturbance;
  disturbance.on_s = spec.on_s;
  disturbance.off_s = spec.off_s;
  disturbance.profile = std::visit(
      [&](const auto& s) -> sim::ForceProfile {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, sim::RandomForceSpec>) {
          const double start = std::max(0.0, spec.on_s);
          const double end = std::min(horizon_s, spec.off_s);
          return sim::RandomForce::make(s.amplitude_N, s.min_frequency_Hz, s.max_frequency_Hz,
                                        s.components, s.seed, start, end);
        } else if constexpr (std::is_same_v<T, sim::CsvForceSpec>) {
          if (!loaded) {
            throw std::invalid_argument("force '" + s.path +
                                        "' is a CSV file: its samples must be loaded first");
          }
          return *loaded;
        } else {
          return s;
        }
      },
      spec.profile);
  return disturbance;
}

Experiment make_experiment(const sim::Scenario& scenario,
                           const model::PlantParameters& design_plant,
                           const LoadedInputs& inputs) {
  const double horizon = scenario.simulation.duration_s;
  return Experiment{scenario, design_plant,
                    build_reference(scenario.reference, horizon, inputs.reference),
                    build_disturbance(scenario.disturbance, horizon, inputs.force)};
}

sim::Simulator make_simulator(const Experiment& experiment) {
  const auto& s = experiment.scenario;
  return sim::Simulator(model::Plant(s.plant), experiment.reference, experiment.disturbance,
                        s.sensors, s.actuator, s.simulation, &cvode::make_integrator);
}

std::vector<double> compound_disturbance(const model::Plant& truth,
                                         const model::DesignModel& design,
                                         const sim::TraceRecorder& trace) {
  const auto x = trace.column("position_m");
  const auto v = trace.column("velocity_m_per_s");
  const auto p1 = trace.column("pressure1_Pa");
  const auto p2 = trace.column("pressure2_Pa");
  const auto xs = trace.column("spool_position_m");
  const auto vs = trace.column("spool_velocity_m_per_s");
  const auto u = trace.column("applied_voltage_V");
  const auto force = trace.column("external_force_N");
  const auto rate = trace.column("external_force_rate_N_per_s");
  // Step of the directional derivative: small against every time scale of the plant (the
  // hydraulic mode is near 1 ms), large enough that rounding stays far below the signal.
  constexpr double kStep_s = 1.0e-7;
  std::vector<double> d(trace.rows());
  for (std::size_t k = 0; k < trace.rows(); ++k) {
    model::PlantState state;
    state << x[k], v[k], p1[k], p2[k], xs[k], vs[k];
    const model::PlantInput input{u[k], force[k]};
    const model::PlantState slope = truth.derivative(state, input);
    const model::PlantState ahead = state + kStep_s * slope;
    const model::PlantState behind = state - kStep_s * slope;
    const double a = truth.acceleration(state, input);
    const double jerk =
        (truth.acceleration(ahead, {u[k], force[k] + kStep_s * rate[k]}) -
         truth.acceleration(behind, {u[k], force[k] - kStep_s * rate[k]})) /
        (2.0 * kStep_s);
    const double predicted =
        design.drift(x[k], v[k], a) + design.input_gain(u[k], state.load_pressure()) * u[k];
    d[k] = jerk - predicted;
  }
  return d;
}

RunOutcome run(const Experiment& experiment, const control::ControllerConfig& config,
               const RunOptions& options) {
  control::AnyController controller = control::make_controller(
      config, experiment.design_plant, experiment.scenario.simulation.control_period_s);
  return std::visit([&](auto& c) { return run_controller(experiment, c, options); }, controller);
}

}  // namespace hydrosteer::analysis
