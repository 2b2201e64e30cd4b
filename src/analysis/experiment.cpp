#include "hydrosteer/analysis/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"

namespace hydrosteer::analysis {

Experiment make_experiment(const sim::Scenario& scenario, const LoadedInputs& inputs) {
  return sim::Assembly(scenario, inputs, &cvode::make_integrator);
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

double disturbance_rate_bound(const std::vector<double>& d, double period_s) {
  if (d.size() < 3) return 0.0;
  std::vector<double> rates(d.size() - 1);
  for (std::size_t k = 0; k + 1 < d.size(); ++k) rates[k] = std::abs(d[k + 1] - d[k]) / period_s;
  const auto nth = rates.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(rates.size() - 1));
  std::nth_element(rates.begin(), nth, rates.end());
  return *nth;
}

RunOutcome run(const Experiment& experiment, const control::ControllerConfig& config,
               const RunOptions& options) {
  control::AnyController controller = experiment.controller(config);
  RunOutcome outcome =
      std::visit([&](auto& c) { return run_controller(experiment, c, options); }, controller);
  outcome.controller_name = std::string(control::type_name(controller));
  return outcome;
}

RunOutcome run(const Experiment& experiment, const RunOptions& options) {
  if (!experiment.scenario().open_loop) return run(experiment, experiment.scenario().controller, options);
  sim::OpenLoopVoltage open_loop = experiment.open_loop();
  RunOutcome outcome = run_controller(experiment, open_loop, options);
  outcome.controller_name = "open_loop";
  return outcome;
}

}  // namespace hydrosteer::analysis
