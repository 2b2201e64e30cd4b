#include "hydrosteer/sim/simulator.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/sim/run_budget.hpp"

namespace hydrosteer::sim {

const char* to_string(RunStatus status) noexcept {
  switch (status) {
    case RunStatus::kCompleted: return "completed";
    case RunStatus::kNonFiniteState: return "non_finite_state";
    case RunStatus::kDiverged: return "diverged";
    case RunStatus::kIntegratorFailure: return "integrator_failure";
  }
  return "unknown";
}

Simulator::Simulator(const model::Plant& plant, Reference reference, Disturbance disturbance,
                     const SensorParameters& sensors, const ActuatorParameters& actuator,
                     const SimulationSettings& settings,
                     ReferenceIntegratorFactory reference_integrator)
    : plant_(plant),
      reference_(std::move(reference)),
      disturbance_(std::move(disturbance)),
      sensors_(sensors, settings.control_period_s),
      actuator_(actuator),
      settings_(settings) {
  if (!(settings.duration_s > 0.0) || !std::isfinite(settings.duration_s)) {
    throw std::invalid_argument("simulation.duration_s must be finite and > 0 s");
  }
  if (!(settings.control_period_s > 0.0) || settings.control_period_s > 1.0) {
    throw std::invalid_argument("simulation.control_period_s must lie in (0, 1] s");
  }
  if (settings.plant_substeps < 1 || settings.plant_substeps > 10000) {
    throw std::invalid_argument("simulation.plant_substeps must lie in [1, 10000]");
  }
  if (settings.adaptive_substeps && (settings.max_plant_substeps < settings.plant_substeps ||
                                     settings.max_plant_substeps > 10000)) {
    throw std::invalid_argument(
        "simulation.max_plant_substeps must lie in [plant_substeps, 10000]");
  }
  if (!(actuator.max_voltage_V > actuator.min_voltage_V)) {
    throw std::invalid_argument("actuator voltage range must be non-empty");
  }
  const double periods = settings.duration_s / settings.control_period_s;
  // llround of a count beyond int64 is undefined; beyond 2^53 k * T_c is no longer exact.
  if (!(periods <= kMaxPeriodCount)) {
    throw std::invalid_argument(
        "simulation.duration_s / control_period_s exceeds 2^53 periods: raise control_period_s "
        "or shorten duration_s");
  }
  periods_ = static_cast<std::int64_t>(std::llround(periods));
  if (std::abs(periods - static_cast<double>(periods_)) > 1e-6 * periods) {
    throw std::invalid_argument(
        "simulation.duration_s must be an integer multiple of control_period_s");
  }
  if (settings.integrator == PlantIntegrator::kCvode) {
    if (reference_integrator == nullptr) {
      throw std::invalid_argument(
          "simulation.integrator = 'cvode' needs the CVODE reference integrator, which this "
          "program was assembled without (link hydrosteer::cvode and pass "
          "hydrosteer::cvode::make_integrator to the Simulator); valid without it: 'rk4', "
          "'euler'");
    }
    reference_integrator_ = reference_integrator(settings.reference_relative_tolerance);
  }
}

void Simulator::require_control_period(double controller_period_s) const {
  const double own = settings_.control_period_s;
  // Relative, not exact: the same configured period may reach the two sides by different
  // arithmetic (a rate converted to a period); a real mismatch is a factor, not 1e-9.
  if (!(std::abs(controller_period_s - own) <= 1.0e-9 * own)) {
    throw std::invalid_argument(fmt::format(
        "the controller was built for a control period of {:g} s but the simulator runs at "
        "simulation.control_period_s = {:g} s: build the controller with the simulator's period",
        controller_period_s, own));
  }
}

model::PlantState Simulator::start() noexcept {
  sensors_.reset();
  model::PlantState state = plant_.rest_state(settings_.initial_position_m);
  plant_.constrain(state, model::PlantInput{0.0, 0.0});
  return state;
}

Simulator::Sample Simulator::sample(std::int64_t k, const model::PlantState& state) noexcept {
  const double t = static_cast<double>(k) * settings_.control_period_s;
  const ForceSample force = disturbance_.evaluate(t);
  // Acceleration with the spool as it stands: the input enters only via the spool, which the
  // state already carries (static valve: set by `constrain` from the held command).
  const double acceleration = plant_.acceleration(state, model::PlantInput{0.0, force.force_N});
  return Sample{t, force, acceleration, sensors_.sample(t, state, acceleration),
                evaluate(reference_, t)};
}

RunStatus Simulator::step(model::PlantState& state, std::int64_t k, double voltage_V) noexcept {
  if (!advance_plant(state, k, voltage_V)) return RunStatus::kIntegratorFailure;
  return check(state);
}

bool Simulator::advance_plant(model::PlantState& state, std::int64_t k, double voltage_V) noexcept {
  const double tc = settings_.control_period_s;
  if (settings_.integrator == PlantIntegrator::kCvode) {
    const bool ok = reference_integrator_->advance(plant_, disturbance_, state,
                                                   static_cast<double>(k) * tc,
                                                   static_cast<double>(k + 1) * tc, voltage_V);
    plant_.constrain(state, model::PlantInput{voltage_V, 0.0});
    return ok;
  }
  double step_start = 0.0;
  // Stages after the step's start see the force's left limit, so a force window that opens or
  // closes on a step boundary acts on the steps inside it only (no first-order error).
  const auto rate = [this, voltage_V, &step_start](double t,
                                                   const model::PlantState& x) noexcept {
    const double force = disturbance_.evaluate_in_step(t, step_start).force_N;
    return plant_.derivative(x, model::PlantInput{voltage_V, force});
  };
  const model::PlantInput held{voltage_V, 0.0};
  plant_.constrain(state, held);  // static valve: the spool takes the new command at t_k
  const int n = substeps_for(state, voltage_V);
  const double h = tc / n;
  for (int j = 0; j < n; ++j) {
    // Sub-step start time from integer indices: t = t_k + j h, no accumulation.
    const double t = static_cast<double>(k) * tc + static_cast<double>(j) * h;
    step_start = t;
    state = settings_.integrator == PlantIntegrator::kEuler ? euler_step(rate, t, state, h)
                                                            : rk4_step(rate, t, state, h);
    plant_.constrain(state, held);
  }
  return true;
}

int Simulator::substeps_for(const model::PlantState& state, double voltage_V) const noexcept {
  const int n = settings_.plant_substeps;
  if (!settings_.adaptive_substeps) return n;
  // RK4's stability interval on the negative real axis is about 2.785; 2.5 leaves a margin.
  constexpr double kStableStepTimesStiffness = 2.5;
  const double stiffness =
      plant_.pressure_stiffness_bound_per_s(state, model::PlantInput{voltage_V, 0.0});
  const double needed = std::ceil(settings_.control_period_s * stiffness / kStableStepTimesStiffness);
  if (!(needed > n)) return n;  // also catches NaN
  return needed >= settings_.max_plant_substeps ? settings_.max_plant_substeps
                                                : static_cast<int>(needed);
}

RunStatus Simulator::check(const model::PlantState& state) const noexcept {
  for (int i = 0; i < model::PlantState::kSize; ++i) {
    if (!std::isfinite(state[i])) return RunStatus::kNonFiniteState;
  }
  if (std::abs(state.velocity()) > limits_.max_abs_velocity_m_per_s ||
      std::abs(state.pressure1()) > limits_.max_abs_pressure_Pa ||
      std::abs(state.pressure2()) > limits_.max_abs_pressure_Pa) {
    return RunStatus::kDiverged;
  }
  return RunStatus::kCompleted;
}

}  // namespace hydrosteer::sim
