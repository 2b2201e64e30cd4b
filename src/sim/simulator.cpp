#include "hydrosteer/sim/simulator.hpp"

#include <array>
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
    : Simulator(plant,
                std::make_shared<const TabulatedReference>(std::move(reference),
                                                           settings.control_period_s, 0, false),
                std::move(disturbance), sensors, actuator, settings, reference_integrator) {}

Simulator::Simulator(const model::Plant& plant, std::shared_ptr<const TabulatedReference> reference,
                     Disturbance disturbance, const SensorParameters& sensors,
                     const ActuatorParameters& actuator, const SimulationSettings& settings,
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
  if (reference_ == nullptr) {
    throw std::invalid_argument("Simulator: the tabulated reference is null");
  }
  // A table for other instants would be wrong, not just slow: evaluate per tick instead.
  if (reference_->tabulated() && (reference_->control_period_s() != settings.control_period_s ||
                                  reference_->periods() != periods_)) {
    reference_ = std::make_shared<const TabulatedReference>(
        reference_->reference(), settings.control_period_s, periods_, false);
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
                reference_->at(k)};
}

RunStatus Simulator::step(model::PlantState& state, std::int64_t k, double voltage_V) noexcept {
  if (!advance_plant(state, k, voltage_V)) return RunStatus::kIntegratorFailure;
  return check(state);
}

bool Simulator::advance_plant(model::PlantState& state, std::int64_t k, double voltage_V) noexcept {
  if (settings_.integrator == PlantIntegrator::kCvode) {
    const double tc = settings_.control_period_s;
    const bool ok = reference_integrator_->advance(plant_, disturbance_, state,
                                                   static_cast<double>(k) * tc,
                                                   static_cast<double>(k + 1) * tc, voltage_V);
    plant_.constrain(state, model::PlantInput{voltage_V, 0.0});
    return ok;
  }
  std::array<PeriodLane, 1> lane{lane_for(state, k, voltage_V)};
  integrate_period(lane, 1);
  return true;
}

Simulator::PeriodLane Simulator::lane_for(model::PlantState& state, std::int64_t k,
                                          double voltage_V) const noexcept {
  plant_.constrain(state, model::PlantInput{voltage_V, 0.0});  // the spool takes u_k at t_k
  const int n = substeps_for(state, voltage_V);
  const double tc = settings_.control_period_s;
  return PeriodLane{this, &state, k, voltage_V, tc, tc / n, n,
                    settings_.integrator == PlantIntegrator::kEuler};
}

template <std::size_t N>
void Simulator::integrate_period(std::array<PeriodLane, N>& lanes, std::size_t count) noexcept {
  int most_substeps = 0;
  for (std::size_t l = 0; l < count; ++l) {
    most_substeps = lanes[l].substeps > most_substeps ? lanes[l].substeps : most_substeps;
  }
  // RK4's stages as rk4_step takes them (integrators.hpp: the same parts, the same operations),
  // Euler's one stage as euler_step takes it; each lane with its own plant, force and period.
  std::array<model::PlantState, N> k1;
  std::array<model::PlantState, N> k2;
  std::array<model::PlantState, N> k3;
  std::array<model::PlantState, N> k4;
  std::array<double, N> t{};
  for (int j = 0; j < most_substeps; ++j) {
    // A lane whose period needs fewer sub-steps than another's is done after its own.
    const auto active = [j](const PeriodLane& lane) { return j < lane.substeps; };
    const auto rk4_active = [&](const PeriodLane& lane) { return active(lane) && !lane.euler; };
    for (std::size_t l = 0; l < count; ++l) {
      const PeriodLane& lane = lanes[l];
      if (!active(lane)) continue;
      // Sub-step start time from integer indices: t = t_k + j h, no accumulation.
      t[l] = static_cast<double>(lane.k) * lane.control_period_s +
             static_cast<double>(j) * lane.substep_s;
      k1[l] = lane.simulator->stage_rate(t[l], t[l], *lane.state, lane.voltage_V);
    }
    for (std::size_t l = 0; l < count; ++l) {
      const PeriodLane& lane = lanes[l];
      if (!rk4_active(lane)) continue;
      k2[l] = lane.simulator->stage_rate(rk4::stage_time(t[l], lane.substep_s, 1), t[l],
                                         rk4::stage_state(*lane.state, lane.substep_s, 1, k1[l]),
                                         lane.voltage_V);
    }
    for (std::size_t l = 0; l < count; ++l) {
      const PeriodLane& lane = lanes[l];
      if (!rk4_active(lane)) continue;
      k3[l] = lane.simulator->stage_rate(rk4::stage_time(t[l], lane.substep_s, 2), t[l],
                                         rk4::stage_state(*lane.state, lane.substep_s, 2, k2[l]),
                                         lane.voltage_V);
    }
    for (std::size_t l = 0; l < count; ++l) {
      const PeriodLane& lane = lanes[l];
      if (!rk4_active(lane)) continue;
      k4[l] = lane.simulator->stage_rate(rk4::stage_time(t[l], lane.substep_s, 3), t[l],
                                         rk4::stage_state(*lane.state, lane.substep_s, 3, k3[l]),
                                         lane.voltage_V);
    }
    for (std::size_t l = 0; l < count; ++l) {
      const PeriodLane& lane = lanes[l];
      if (!active(lane)) continue;
      model::PlantState& x = *lane.state;
      x = lane.euler ? model::PlantState(x + lane.substep_s * k1[l])
                     : rk4::combine(x, lane.substep_s, k1[l], k2[l], k3[l], k4[l]);
      lane.simulator->plant_.constrain(x, model::PlantInput{lane.voltage_V, 0.0});
    }
  }
}

// --- Stepper ---------------------------------------------------------------------------------

Stepper::Stepper(Simulator& simulator) noexcept
    : simulator_(&simulator), state_(simulator.start()) {}

Stepper::Stepper(Simulator& simulator, std::int64_t k, const model::PlantState& state) noexcept
    : simulator_(&simulator), state_(state), tick_(k) {}

RunStatus Stepper::advance(Simulator& plant) noexcept {
  if (stopped()) return status_;
  return conclude(plant.step(state_, tick_, held_V_));
}

RunStatus Stepper::conclude(RunStatus status) noexcept {
  if (status == RunStatus::kCompleted) {
    ++tick_;
    return status;
  }
  status_ = status;
  result_.status = status;
  // An integrator failure stops at the last good instant; a bad state at the instant it was
  // reached.
  if (status != RunStatus::kIntegratorFailure) {
    result_.stop_time_s =
        static_cast<double>(tick_ + 1) * simulator_->settings().control_period_s;
  }
  result_.final_state = state_;
  return status;
}

void Stepper::advance_together(std::span<Stepper* const> steppers) noexcept {
  constexpr std::size_t kLanes = Simulator::kMaxLockstepRuns;
  std::array<Simulator::PeriodLane, kLanes> lanes;
  std::array<Stepper*, kLanes> owners;
  std::size_t count = 0;
  for (Stepper* stepper : steppers) {
    if (stepper->stopped()) continue;
    Simulator& s = *stepper->simulator_;
    if (s.settings_.integrator == PlantIntegrator::kCvode || count == kLanes) {
      (void)stepper->advance();
      continue;
    }
    lanes[count] = s.lane_for(stepper->state_, stepper->tick_, stepper->held_V_);
    owners[count] = stepper;
    ++count;
  }
  Simulator::integrate_period(lanes, count);
  for (std::size_t l = 0; l < count; ++l) {
    (void)owners[l]->conclude(owners[l]->simulator_->check(owners[l]->state_));
  }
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
