#include "hydrosteer/sim/simulator.hpp"

#include "hydrosteer/model/feasibility.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "hydrosteer/sim/run_budget.hpp"

namespace hydrosteer::sim {

const char* to_string(RunStatus status) noexcept {
  switch (status) {
    case RunStatus::kCompleted: return "completed";
    case RunStatus::kNonFiniteState: return "non_finite_state";
    case RunStatus::kDiverged: return "diverged";
    case RunStatus::kIntegratorFailure: return "integrator_failure";
    case RunStatus::kInterrupted: return "interrupted";
  }
  return "unknown";
}

std::optional<std::int64_t> whole_periods(double duration_s, double control_period_s) noexcept {
  const double periods = duration_s / control_period_s;
  // llround of a count beyond int64 is undefined; beyond 2^53 k * T_c is no longer exact.
  if (!(periods <= kMaxPeriodCount) || !(periods >= 0.0)) return std::nullopt;
  const auto k = static_cast<std::int64_t>(std::llround(periods));
  if (k < 1 || std::abs(periods - static_cast<double>(k)) > 1e-6 * periods) return std::nullopt;
  return k;
}

namespace {

/// The rows of a struct's table the value breaks, as errors keyed "<section>.<key>" (`section`
/// is the struct's table in a scenario file, sim::tables::scenario_tables()).
template <class S>
void check_table_bounds(std::vector<FieldError>& errors, std::string_view table, const S& object) {
  const std::string section(table);
  for_each_field<S>([&](const auto& row) {
    if constexpr (requires { row.bounds; }) {
      const double value = object.*(row.member);
      if (!std::isfinite(value) || !row.bounds.contains(value)) {
        errors.push_back({section + "." + std::string(row.key), value,
                          fmt::format("{:g} is out of range: must be a finite value in {} {}",
                                      value, row.bounds.describe(), row.unit)});
      }
    } else if constexpr (requires { row.lower; }) {
      const auto value = object.*(row.member);
      if (std::cmp_less(value, row.lower) || std::cmp_greater(value, row.upper)) {
        errors.push_back({section + "." + std::string(row.key), static_cast<double>(value),
                          fmt::format("{} is out of range: must be an integer in [{}, {}]", value,
                                      row.lower, row.upper)});
      }
    }
  });
}

}  // namespace

std::vector<FieldError> validate(const SimulationSettings& s, const ActuatorParameters& actuator) {
  std::vector<FieldError> errors;
  check_table_bounds(errors, "simulation", s);
  check_table_bounds(errors, "actuator", actuator);
  if (!errors.empty()) return errors;  // the rules below combine fields that must each be valid
  if (auto too_many = period_count_error(s.duration_s, s.control_period_s)) {
    errors.push_back(std::move(*too_many));
  } else if (!whole_periods(s.duration_s, s.control_period_s)) {
    errors.push_back({"simulation.duration_s", s.duration_s,
                      fmt::format("must be a positive integer multiple of control_period_s "
                                  "({:g} s)",
                                  s.control_period_s)});
  }
  if (s.adaptive_substeps && s.max_plant_substeps < s.plant_substeps) {
    errors.push_back({"simulation.max_plant_substeps", static_cast<double>(s.max_plant_substeps),
                      fmt::format("must be >= plant_substeps ({})", s.plant_substeps)});
  }
  if (!(actuator.max_voltage_V > actuator.min_voltage_V)) {
    errors.push_back({"actuator.max_voltage_V", actuator.max_voltage_V,
                      fmt::format("must exceed min_voltage_V ({:g} V)", actuator.min_voltage_V)});
  }
  return errors;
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
      actuator_delay_(actuator, settings.control_period_s),
      settings_(settings) {
  if (const auto errors = validate(settings, actuator); !errors.empty()) {
    throw std::invalid_argument(errors.front().key + ": " + errors.front().message);
  }
  periods_ = *whole_periods(settings.duration_s, settings.control_period_s);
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
  actuator_delay_.reset();
  model::PlantState state = plant_.rest_state(settings_.initial_position_m);
  plant_.constrain(state, model::PlantInput{0.0, 0.0});
  // Before t = 0 the plant rests in this state: what a delayed channel reads first.
  for (std::size_t c = 0; c < Sensors::kChannels; ++c) {
    if (sensors_.tap_offset_s(c) > 0.0) sensors_.record_tap(c, state);
  }
  return state;
}

void Simulator::read_sensor_memory(std::span<double> out) const noexcept {
  if (out.size() != sensor_memory_size()) return;
  const std::size_t n = sensors_.memory_size();
  sensors_.read_memory(out.first(n));
  actuator_delay_.read_memory(out.subspan(n));
}

void Simulator::write_sensor_memory(std::span<const double> in) noexcept {
  if (in.size() != sensor_memory_size()) return;
  const std::size_t n = sensors_.memory_size();
  sensors_.write_memory(in.first(n));
  actuator_delay_.write_memory(in.subspan(n));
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

RunStatus Simulator::step(Simulator& source, model::PlantState& state, std::int64_t k,
                          double voltage_V) noexcept {
  if (!delays_inside_period()) {
    // The path of a rig without delays inside the period: the model's own period integration.
    if (!source.advance_plant_immediate(state, k, voltage_V)) {
      return RunStatus::kIntegratorFailure;
    }
    return source.check(state);
  }
  if (!integrate_delayed(source, state, k, actuator_delay_.push(voltage_V))) {
    return RunStatus::kIntegratorFailure;
  }
  return source.check(state);
}

bool Simulator::advance_plant(model::PlantState& state, std::int64_t k, double voltage_V) noexcept {
  if (!sensors_.has_taps()) return advance_plant_immediate(state, k, voltage_V);
  return integrate_delayed(*this, state, k, ActuatorDelayLine::Held{voltage_V, voltage_V, 0.0});
}

bool Simulator::integrate_delayed(Simulator& source, model::PlantState& state,
                                  std::int64_t k, const ActuatorDelayLine::Held& held) noexcept {
  const double tc = settings_.control_period_s;
  const bool split = held.switch_offset_s > 0.0;
  if (source.settings_.integrator == PlantIntegrator::kCvode) {
    if (!split) return integrate_segment_cvode(source, state, k, 0.0, tc, held.after_V);
    return integrate_segment_cvode(source, state, k, 0.0, held.switch_offset_s, held.before_V) &&
           integrate_segment_cvode(source, state, k, held.switch_offset_s, tc, held.after_V);
  }
  if (split) {
    integrate_segment(source, state, k, 0.0, held.switch_offset_s, held.before_V);
    integrate_segment(source, state, k, held.switch_offset_s, tc, held.after_V);
  } else {
    integrate_segment(source, state, k, 0.0, tc, held.after_V);
  }
  return true;
}

bool Simulator::integrate_segment_cvode(Simulator& source, model::PlantState& state,
                                        std::int64_t k, double begin_s, double end_s,
                                        double voltage_V) noexcept {
  const double tc = settings_.control_period_s;
  const double t_k = static_cast<double>(k) * tc;
  const model::PlantInput held{voltage_V, 0.0};
  // Stop at each tap instant inside the segment, in time order (at most one per channel).
  double from_s = begin_s;
  for (;;) {
    double next_s = end_s;
    for (std::size_t c = 0; c < Sensors::kChannels; ++c) {
      const double tap = sensors_.tap_offset_s(c);
      if (tap > from_s && tap < next_s) next_s = tap;
    }
    const double t1 = next_s == tc ? static_cast<double>(k + 1) * tc : t_k + next_s;
    const bool ok = source.reference_integrator_->advance(source.plant_, source.disturbance_, state,
                                                         t_k + from_s, t1, voltage_V);
    source.plant_.constrain(state, held);
    if (!ok) return false;
    for (std::size_t c = 0; c < Sensors::kChannels; ++c) {
      const double tap = sensors_.tap_offset_s(c);
      if (tap > from_s && tap <= next_s) sensors_.record_tap(c, state);
    }
    if (next_s >= end_s) return true;
    from_s = next_s;
  }
}

void Simulator::integrate_segment(Simulator& source, model::PlantState& state, std::int64_t k,
                                  double begin_s, double end_s, double voltage_V) noexcept {
  const double tc = settings_.control_period_s;
  double step_start = 0.0;
  const auto rate = [&source, voltage_V, &step_start](double t,
                                                     const model::PlantState& x) noexcept {
    return source.stage_rate(t, step_start, x, voltage_V);
  };
  const model::PlantInput held{voltage_V, 0.0};
  source.plant_.constrain(state, held);  // static valve: the spool takes the new voltage here
  const int per_period = source.substeps_for(state, voltage_V);
  // A whole period: N_k sub-steps of T/N_k. A part of one (the actuator's switch splits the
  // period): the same step length or shorter, at least one sub-step.
  const bool whole = begin_s == 0.0 && end_s == tc;
  const int n = whole ? per_period
                      : std::max(1, static_cast<int>(std::ceil(per_period * (end_s - begin_s) / tc)));
  const double h = whole ? tc / n : (end_s - begin_s) / n;
  const bool euler = source.settings_.integrator == PlantIntegrator::kEuler;
  const bool taps = sensors_.has_taps();
  for (int j = 0; j < n; ++j) {
    // Sub-step start time from integer indices: t = t_k + begin + j h, no accumulation.
    const double offset = begin_s + static_cast<double>(j) * h;
    const double t = static_cast<double>(k) * tc + offset;
    step_start = t;
    const double offset_end = j + 1 == n ? end_s : begin_s + static_cast<double>(j + 1) * h;
    bool tapped = false;
    if (taps) {
      for (std::size_t c = 0; c < Sensors::kChannels; ++c) {
        const double tap = sensors_.tap_offset_s(c);
        tapped = tapped || (tap > offset && tap <= offset_end);
      }
    }
    // The step with its first slope kept, and (where a tap falls in it) the slope at its end
    // (the left limit of the force): the two slopes and two states of RK4's cubic Hermite
    // dense output.
    const model::PlantState x0 = state;
    const model::PlantState f0 = rate(t, x0);
    state = euler ? euler_step_from(x0, h, f0) : rk4_step_from(rate, t, x0, h, f0);
    source.plant_.constrain(state, held);
    if (tapped) record_taps(offset, offset_end, h, x0, f0, state, rate(t + h, state));
  }
}

void Simulator::record_taps(double offset_s, double offset_end_s, double h,
                            const model::PlantState& x0, const model::PlantState& f0,
                            const model::PlantState& x1, const model::PlantState& f1) noexcept {
  for (std::size_t c = 0; c < Sensors::kChannels; ++c) {
    const double tap = sensors_.tap_offset_s(c);
    if (!(tap > offset_s && tap <= offset_end_s)) continue;
    // Cubic Hermite basis at theta in (0, 1]: x(theta) = h00 x0 + h10 h f0 + h01 x1 + h11 h f1.
    const double theta = std::min(1.0, (tap - offset_s) / h);
    const double t2 = theta * theta;
    const double t3 = t2 * theta;
    const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    const double h10 = t3 - 2.0 * t2 + theta;
    const double h01 = -2.0 * t3 + 3.0 * t2;
    const double h11 = t3 - t2;
    const model::PlantState at_tap(h00 * x0 + (h10 * h) * f0 + h01 * x1 + (h11 * h) * f1);
    sensors_.record_tap(c, at_tap);
  }
}

bool Simulator::advance_plant_immediate(model::PlantState& state, std::int64_t k,
                                        double voltage_V) noexcept {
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
  return conclude(simulator_->step(plant, state_, tick_, held_V_));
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
    // A run with delays inside the period (actuator switch, sensor taps) steps alone.
    if (s.settings_.integrator == PlantIntegrator::kCvode || count == kLanes ||
        s.delays_inside_period()) {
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
  // Every stiff mode: the pressures' (state-dependent: open edges near zero drop) and the
  // spool's (the same in every state; an overdamped spool's fast pole). h |lambda| <= 2.5 is
  // inside RK4's stability region for any eigenvalue in the left half-plane.
  const double stiffness =
      std::max(plant_.pressure_stiffness_bound_per_s(state, model::PlantInput{voltage_V, 0.0}),
               model::spool_stiffness_per_s(plant_.parameters().valve));
  const double needed =
      std::ceil(settings_.control_period_s * stiffness / model::kRk4StableStepTimesStiffness);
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
