#pragma once
/// \file
/// The closed-loop simulator. It owns time: instant k is at t_k = k * T_c (never an accumulated
/// sum), and the plant step is h = T_c / N for an integer number N of sub-steps.
///
/// Order of one control tick k (t_k = k T_c):
///   1. sample the sensors on the true plant state x(t_k)           -> measurement
///   2. evaluate the reference r(t_k) and its derivatives            -> reference
///   3. update the controller (measurement, reference)                -> command
///   4. pass the command through the D/A stage (saturate, quantise)   -> applied voltage u_k
///   5. record tick k (state, reference, measurement, command, u_k, F_L(t_k), controller signals)
///   6. hold u_k and integrate the plant over [t_k, t_k+1] in N_k sub-steps (N, or more when the
///      adaptive rule asks for it), the external force evaluated at every integrator stage;
///      project the state (cavitation, spool travel) after each sub-step. With an actuator
///      delay (ActuatorParameters::delay_s) the valve holds the delayed commands instead: the
///      period is integrated in two segments split at the switch instant when the delay has a
///      fraction of a period. A sensor channel with a fractional delay has the state at its tap
///      instant recorded on the way (Sensors::record_tap; docs/model.md, "Sensor and actuator
///      latency").
///   7. check the state: a non-finite or diverging state stops the run, reporting the time and
///      the state; what was recorded so far is kept
/// After the last period the final instant t_K = duration is sampled and recorded (1-5) too.
/// A sim::Stepper (below) takes these steps; it is the one way to drive a simulator (`run`,
/// the lockstep runs of analysis/interleaved.hpp, the runtime's sim backend, the HIL plant
/// server, the sampled-loop analysis).

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/parameter_limits.hpp"
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/disturbance.hpp"
#include "hydrosteer/sim/integrators.hpp"
#include "hydrosteer/sim/reference.hpp"
#include "hydrosteer/sim/reference_integrator.hpp"
#include "hydrosteer/sim/sensors.hpp"

namespace hydrosteer::sim {

struct SimulationSettings {
  double duration_s = 6.0;
  double control_period_s = 1.0e-3;  ///< T_c: 1 kHz as on the paper's xPC target
  /// N: plant step h = T_c / N. 2 (h = 0.5 ms): 4 nm max position error against CVODE on the
  /// 6 s closed-loop sine (1 sub-step: 70 nm, but RK4 is then unstable in the laminar region,
  /// h > 0.875 ms; a piston stalled on an end stop with the valve open needs h < 62 us, N >= 17).
  /// See docs/model.md, "Integration step", and tests/sim/integrator_test.cpp.
  int plant_substeps = 2;
  /// Raise N in a period whose stiffest mode needs it for RK4 stability:
  /// N_k = clamp(ceil(T_c * lambda_max / 2.5), plant_substeps, max_plant_substeps), with
  /// lambda_max the larger of Plant::pressure_stiffness_bound_per_s at t_k (open edges at zero
  /// drop) and the spool's model::spool_stiffness_per_s (an overdamped spool's fast pole: zeta 5
  /// at 1500 rad/s is 14 848 1/s, N_k >= 6). A centred piston with the static or the Table 1
  /// spool keeps N_k = plant_substeps; a piston stalled on an end stop with the valve open gets
  /// about 18 (docs/model.md, "Integration step").
  bool adaptive_substeps = true;
  int max_plant_substeps = 64;  ///< upper bound of the adaptive N_k
  PlantIntegrator integrator = PlantIntegrator::kRk4;
  double reference_relative_tolerance = 1.0e-10;  ///< CVODE only
  double initial_position_m = 0.0;   ///< the piston starts at rest here, chambers at p_s/2
};

/// The control periods K = round(duration_s / control_period_s) of a run when its duration is
/// a whole number of them (to 1e-6 K: the same configured times may reach here by different
/// arithmetic), at least one and at most 2^53 (k T_c stays exact); nullopt otherwise. The one
/// "whole number of periods" rule: the Simulator, sim::validate and `run --duration` read it.
[[nodiscard]] std::optional<std::int64_t> whole_periods(double duration_s,
                                                        double control_period_s) noexcept;

/// Every rule on a run's settings and its D/A stage, in one place: each field's bounds from
/// its table (Describe<SimulationSettings>, Describe<ActuatorParameters>), a whole number of
/// control periods (whole_periods), max_plant_substeps >= plant_substeps when adaptive, and a
/// non-empty D/A range. Keys are dotted TOML paths ("simulation.duration_s"); empty: valid.
/// The Simulator's constructor throws the first; sim::validate(Scenario), which the loader
/// reports with file:line, includes them all.
[[nodiscard]] std::vector<FieldError> validate(const SimulationSettings& settings,
                                               const ActuatorParameters& actuator);

/// Everything that happened at one control instant, handed to the observer.
struct TickRecord {
  std::int64_t index;
  double time_s;
  const model::PlantState& state;
  double acceleration_m_per_s2;
  const control::ReferenceSample& reference;
  const control::Measurement& measurement;
  const control::Command& command;
  double applied_voltage_V;
  ForceSample disturbance;
};

/// Observer that records nothing (the fast path).
struct NullObserver {
  void on_tick(const TickRecord&, std::span<const double>) noexcept {}
};

/// How a run ended. The simulator returns the first four; kInterrupted is the real-time
/// runtime's: a run stopped before its planned end (a signal, `ctl stop`, the overrun policy).
enum class RunStatus { kCompleted, kNonFiniteState, kDiverged, kIntegratorFailure, kInterrupted };

struct RunResult {
  RunStatus status = RunStatus::kCompleted;
  std::int64_t ticks_recorded = 0;
  double stop_time_s = 0.0;        ///< time of the last good instant, or of the failure
  model::PlantState final_state;   ///< last state (the offending one when the run failed)
  [[nodiscard]] bool ok() const noexcept { return status == RunStatus::kCompleted; }
};

[[nodiscard]] const char* to_string(RunStatus status) noexcept;

/// Bounds beyond which a state counts as diverged (far outside anything physical).
struct DivergenceLimits {
  double max_abs_velocity_m_per_s = 50.0;
  double max_abs_pressure_Pa = 1.0e9;
};

class Stepper;

class Simulator {
 public:
  /// Validates the settings (throws std::invalid_argument). Copies the plant (it is small and
  /// immutable), the reference and the disturbance. `reference_integrator` builds the stiff
  /// integrator used when settings.integrator is kCvode (e.g. hydrosteer::cvode::make_integrator);
  /// with kCvode and no factory the constructor throws std::invalid_argument.
  Simulator(const model::Plant& plant, Reference reference, Disturbance disturbance,
            const SensorParameters& sensors, const ActuatorParameters& actuator,
            const SimulationSettings& settings,
            ReferenceIntegratorFactory reference_integrator = nullptr);

  /// The same with a tabulated reference shared with other simulators (sim::Assembly hands
  /// every simulator it builds the one it built): sample k reads r(t_k) from the table instead
  /// of evaluating it, bit-identically. A table built for another control period or period
  /// count is not used (the simulator then evaluates its reference per tick); a null one is
  /// refused (std::invalid_argument).
  Simulator(const model::Plant& plant, std::shared_ptr<const TabulatedReference> reference,
            Disturbance disturbance, const SensorParameters& sensors,
            const ActuatorParameters& actuator, const SimulationSettings& settings,
            ReferenceIntegratorFactory reference_integrator = nullptr);

  // Movable: the reference integrator is handed the plant and the disturbance on every call
  // and keeps no pointer into this object (tests/sim/simulator_test.cpp moves a CVODE one).
  Simulator(Simulator&&) noexcept = default;
  Simulator& operator=(Simulator&&) noexcept = default;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;
  ~Simulator() = default;

  [[nodiscard]] const SimulationSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] const model::Plant& plant() const noexcept { return plant_; }
  [[nodiscard]] const Reference& reference() const noexcept { return reference_->reference(); }
  /// True when sample k reads the reference from a table (see the constructor).
  [[nodiscard]] bool reference_tabulated() const noexcept { return reference_->tabulated(); }
  [[nodiscard]] const Disturbance& disturbance() const noexcept { return disturbance_; }
  /// Number of control periods K = round(duration / T_c); K + 1 instants are recorded.
  [[nodiscard]] std::int64_t period_count() const noexcept { return periods_; }

  /// Runs one closed-loop simulation from rest. The controller is reset first; sensors are
  /// re-seeded, so two runs with the same inputs are bit-identical. Throws
  /// std::invalid_argument, before the first tick, for a controller built for another control
  /// period (require_control_period).
  template <control::ControllerLike C, class Observer = NullObserver>
  RunResult run(C& controller, Observer& observer);

  template <control::ControllerLike C>
  RunResult run(C& controller) {
    NullObserver none;
    return run(controller, none);
  }

  // --- driving it ------------------------------------------------------------------------
  // There is one way to drive a simulator: a sim::Stepper (below) holds a run's state (the
  // plant at instant k, the voltage held over [t_k, t_k+1], why the plant stopped) and steps
  // it. `run` is begin_run, then, tick after tick, the stepper's close_loop (steps 1-5) and
  // advance (steps 6-7). analysis::run_lockstep does the same for a group of runs with their
  // plant steps taken together (Stepper::advance_together); the real-time runtime's sim
  // backend and the HIL plant server drive a stepper from outside (sample, actuate, advance).
  // Every one of them integrates a period with the one sub-step loop (integrate_period), so
  // each computes a run bit for bit as `run` does.

  /// What `run` does before its first tick: checks the controller's period (throws
  /// std::invalid_argument), resets the controller, and returns a stepper at rest at instant
  /// 0 (sensors re-seeded).
  template <control::ControllerLike C>
  [[nodiscard]] Stepper begin_run(C& controller);

  /// Throws std::invalid_argument unless `controller_period_s` is this simulator's control
  /// period T_c (to a relative 1e-9: the same configured value, whatever its rounding path).
  /// `run` calls it; a loop that steps the plant from outside calls it once before starting.
  void require_control_period(double controller_period_s) const;

  /// What the plant side produces at instant k (steps 1-2 of a tick).
  struct Sample {
    double time_s;
    ForceSample disturbance;
    double acceleration_m_per_s2;  ///< true acceleration with the spool as it stands
    control::Measurement measurement;
    control::ReferenceSample reference;
  };

  /// Step 4: the D/A stage (saturate, quantise) applied to a controller's command.
  [[nodiscard]] double actuate_command(double command_V) const noexcept {
    return actuate(command_V, actuator_);
  }

  /// Integrates `state` over one control period [t_k, t_k+1] with `voltage_V` held at the
  /// valve from t_k: the integration a stepper's advance does, without its state check and
  /// without the actuator's delay line (sensor taps are recorded as by advance). Public for
  /// open-loop tools, benchmarks and tests that drive the plant's integration alone.
  [[nodiscard]] bool advance_plant(model::PlantState& state, std::int64_t k,
                                   double voltage_V) noexcept;

  /// Runs a Stepper::advance_together takes stage by stage together (more: each alone).
  static constexpr std::size_t kMaxLockstepRuns = 16;

  /// The I/O chain's memory, which the sampled-loop analysis (analysis/sampled_loop.hpp)
  /// treats as part of the loop's state: the sensors' (delay lines, taps, low-pass states;
  /// Sensors::read_memory), then the actuator's delay line (ActuatorDelayLine::read_memory).
  [[nodiscard]] std::size_t sensor_memory_size() const noexcept {
    return sensors_.memory_size() + actuator_delay_.memory_size();
  }
  void read_sensor_memory(std::span<double> out) const noexcept;
  void write_sensor_memory(std::span<const double> in) noexcept;
  /// True when a sensor channel or the actuator is delayed by a fraction of a period, or the
  /// actuator by whole periods: a step then does more than hold u_k over one integration (and
  /// steps alone in Stepper::advance_together).
  [[nodiscard]] bool delays_inside_period() const noexcept {
    return sensors_.has_taps() || !actuator_delay_.immediate();
  }

  /// Sub-steps used for the period starting in `state` with the held voltage (N_k above).
  [[nodiscard]] int substeps_for(const model::PlantState& state, double voltage_V) const noexcept;

 private:
  friend class Stepper;

  /// The initial state of a run (rest at the initial position, constrained); re-seeds the
  /// sensors so every run from start() sees the same noise.
  [[nodiscard]] model::PlantState start() noexcept;
  /// Steps 1-2 of tick k on the true state: sensors and reference at t_k = k T_c.
  [[nodiscard]] Sample sample(std::int64_t k, const model::PlantState& state) noexcept;
  /// Steps 6-7: enter `voltage_V` (u_k, the D/A output of tick k) into the actuator's delay
  /// line, integrate [t_k, t_k+1] with what the valve holds then (u_k itself without an
  /// actuator delay) and check the new state, the plant model (and the force, the integrator)
  /// taken from `source`: this simulator, or a simulator of the same rig with other plant
  /// parameters (the runtime's supply_loss fault), while the delay line and the sensors' taps
  /// stay this simulator's. kCompleted when the state is good; otherwise why the run must stop
  /// (`state` is then the offending one). Steps come in tick order from start().
  [[nodiscard]] RunStatus step(Simulator& source, model::PlantState& state, std::int64_t k,
                               double voltage_V) noexcept;
  /// The integration of [t_k, t_k+1] with what the valve holds (one segment, or two split at
  /// the actuator's switch instant), recording the sensors' taps; `source` as for step.
  [[nodiscard]] bool integrate_delayed(Simulator& source, model::PlantState& state,
                                       std::int64_t k,
                                       const ActuatorDelayLine::Held& held) noexcept;
  /// The fixed-step integration of [t_k + begin_s, t_k + end_s] with `voltage_V` held.
  void integrate_segment(Simulator& source, model::PlantState& state, std::int64_t k,
                         double begin_s, double end_s, double voltage_V) noexcept;
  /// The same with CVODE, stopping at each tap instant inside the segment.
  [[nodiscard]] bool integrate_segment_cvode(Simulator& source, model::PlantState& state,
                                             std::int64_t k, double begin_s, double end_s,
                                             double voltage_V) noexcept;
  /// Records the taps of the sub-step [t0, t0 + h] (offsets (offset_s, offset_end_s] into the
  /// period) from its end states and slopes: cubic Hermite interpolation, RK4's dense output.
  void record_taps(double offset_s, double offset_end_s, double h, const model::PlantState& x0,
                   const model::PlantState& f0, const model::PlantState& x1,
                   const model::PlantState& f1) noexcept;

  /// advance_plant of a rig without sensor taps: the period lane (or CVODE) with `voltage_V`.
  [[nodiscard]] bool advance_plant_immediate(model::PlantState& state, std::int64_t k,
                                             double voltage_V) noexcept;

  /// One period [t_k, t_k+1] of one run's explicit (rk4 or euler) integration.
  struct PeriodLane {
    const Simulator* simulator;
    model::PlantState* state;
    std::int64_t k;
    double voltage_V;
    double control_period_s;
    double substep_s;  ///< h = T_c / N_k
    int substeps;      ///< N_k
    bool euler;
  };
  /// Constrains `state` for the held voltage (a static valve's spool takes the new command at
  /// t_k) and describes its period: the sub-step count N_k is chosen on the constrained state.
  [[nodiscard]] PeriodLane lane_for(model::PlantState& state, std::int64_t k,
                                    double voltage_V) const noexcept;
  /// The sub-step loop, written once: the first `count` lanes' periods, each in its own N_k
  /// sub-steps at t = t_k + j h (integer indices, no accumulation), every sub-step's stages
  /// taken lane by lane so independent runs overlap on the core, the state projected
  /// (cavitation, spool travel) after each sub-step. One lane is advance_plant; several are
  /// Stepper::advance_together.
  template <std::size_t N>
  static void integrate_period(std::array<PeriodLane, N>& lanes, std::size_t count) noexcept;
  [[nodiscard]] RunStatus check(const model::PlantState& state) const noexcept;
  /// The plant's rate at an integrator stage at `t_s` of a step that starts at
  /// `step_start_s`, with the held voltage. Stages after the step's start see the force's
  /// left limit, so a force window that opens or closes on a step boundary acts on the steps
  /// inside it only (no first-order error).
  [[nodiscard]] model::PlantState stage_rate(double t_s, double step_start_s,
                                             const model::PlantState& x,
                                             double voltage_V) const noexcept {
    const double force = disturbance_.evaluate_in_step(t_s, step_start_s).force_N;
    return plant_.derivative(x, model::PlantInput{voltage_V, force});
  }

  model::Plant plant_;
  std::shared_ptr<const TabulatedReference> reference_;  ///< never null
  Disturbance disturbance_;
  Sensors sensors_;
  ActuatorParameters actuator_;
  ActuatorDelayLine actuator_delay_;
  SimulationSettings settings_;
  DivergenceLimits limits_;
  std::int64_t periods_;
  std::unique_ptr<ReferenceIntegrator> reference_integrator_;  ///< set when integrator is kCvode
};

/// A run of a Simulator in progress, and the one way to drive one (in Drake's terms the
/// Context of a run with Simulator::AdvanceTo in one small object): the plant state at instant
/// tick() = k, the voltage held over the period [t_k, t_k+1] that starts there, and the run's
/// status. Per tick (the order of the file comment): sample() (steps 1-2), the controller (3),
/// actuate() (4), recording (5), advance() (6-7); close_loop() is steps 1-5 with a controller
/// and an observer, as Simulator::run takes them. It refers to its simulator (which must
/// outlive it and holds the sensors' state); it allocates nothing.
class Stepper {
 public:
  /// A run from rest (the sensors re-seeded) at instant 0 with 0 V held.
  explicit Stepper(Simulator& simulator) noexcept;
  /// The plant in `state` at instant k with the sensors as they stand (the sampled-loop
  /// analysis steps the loop from states it sets).
  Stepper(Simulator& simulator, std::int64_t k, const model::PlantState& state) noexcept;

  [[nodiscard]] std::int64_t tick() const noexcept { return tick_; }
  [[nodiscard]] const model::PlantState& state() const noexcept { return state_; }
  [[nodiscard]] double held_voltage_V() const noexcept { return held_V_; }
  /// kCompleted while the plant runs; otherwise why it stopped (state() is the offending
  /// state, and the stepper no longer moves).
  [[nodiscard]] RunStatus status() const noexcept { return status_; }
  [[nodiscard]] bool stopped() const noexcept { return status_ != RunStatus::kCompleted; }
  [[nodiscard]] Simulator& simulator() const noexcept { return *simulator_; }

  /// Steps 1-2 at the current instant t_k: sensors on the true state, the reference.
  [[nodiscard]] Simulator::Sample sample() noexcept { return simulator_->sample(tick_, state_); }
  /// Step 4: the command through the D/A stage; the output is held over [t_k, t_k+1] and
  /// returned.
  double actuate(double command_V) noexcept {
    held_V_ = simulator_->actuate_command(command_V);
    return held_V_;
  }
  /// Holds a voltage that already went through the D/A (or one the caller perturbs) over
  /// [t_k, t_k+1].
  void hold(double voltage_V) noexcept { held_V_ = voltage_V; }
  /// Steps 6-7: integrates [t_k, t_k+1] with the held voltage and checks the state; on
  /// success moves to instant k+1. Returns status().
  RunStatus advance() noexcept { return advance(*simulator_); }
  /// The same with the plant model of `plant`, a simulator of the same rig with other plant
  /// parameters (the runtime's supply_loss fault); the sensors, the reference and the time
  /// stay this stepper's.
  RunStatus advance(Simulator& plant) noexcept;
  /// advance() of each stepper (a stopped one stays put), the explicit-integrator ones taken
  /// sub-step by sub-step and stage by stage together, so the dependency chains of the
  /// independent runs overlap on the core. Bit-identical to advancing them one by one. At
  /// most Simulator::kMaxLockstepRuns together (more: each alone); no allocation.
  static void advance_together(std::span<Stepper* const> steppers) noexcept;

  // --- the closed loop as Simulator::run takes it -------------------------------------------
  /// Steps 1-5 at the current instant with `controller` and `observer`. Returns false when
  /// the run is over (t_k was the last instant K, or the plant had stopped), true when
  /// advance() comes next. Allocates nothing (with an observer that allocates nothing).
  template <control::ControllerLike C, class Observer>
  bool close_loop(C& controller, Observer& observer);
  /// What Simulator::run returns for the run so far.
  [[nodiscard]] const RunResult& result() const noexcept { return result_; }

 private:
  /// Records the outcome of steps 6-7 and moves to the next instant if the state is good.
  RunStatus conclude(RunStatus status) noexcept;

  Simulator* simulator_;
  model::PlantState state_;
  std::int64_t tick_ = 0;
  double held_V_ = 0.0;
  RunStatus status_ = RunStatus::kCompleted;
  bool last_instant_seen_ = false;  ///< close_loop observed instant K
  RunResult result_;
};

template <control::ControllerLike C>
Stepper Simulator::begin_run(C& controller) {
  require_control_period(controller.control_period_s());
  controller.reset();
  return Stepper(*this);
}

template <control::ControllerLike C, class Observer>
bool Stepper::close_loop(C& controller, Observer& observer) {
  if (last_instant_seen_ || stopped()) return false;
  const std::int64_t k = tick_;
  const Simulator::Sample s = sample();
  const control::Command command = controller.update(s.measurement, s.reference);
  const double voltage = actuate(command.voltage_V);
  const auto signals = controller.signals();
  observer.on_tick(TickRecord{k, s.time_s, state_, s.acceleration_m_per_s2, s.reference,
                              s.measurement, command, voltage, s.disturbance},
                   std::span<const double>(signals));
  result_.ticks_recorded = k + 1;
  result_.stop_time_s = s.time_s;
  result_.final_state = state_;
  if (k >= simulator_->period_count()) {
    last_instant_seen_ = true;
    return false;
  }
  return true;
}

template <control::ControllerLike C, class Observer>
RunResult Simulator::run(C& controller, Observer& observer) {
  Stepper stepper = begin_run(controller);
  while (stepper.close_loop(controller, observer) &&
         stepper.advance() == RunStatus::kCompleted) {
  }
  return stepper.result();
}

}  // namespace hydrosteer::sim

// --- parameter tables (Describe<>): keys, units, bounds, docs; defaults are S{} --------------

namespace hydrosteer {

template <>
struct Describe<sim::SimulationSettings> {
  using S = sim::SimulationSettings;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(duration_s, "s", {0.0, 1.0e6, true, false},
                       "Simulated time; an integer multiple of control_period_s (the paper's "
                       "runs: 6 s)."),
      HYDROSTEER_FIELD(control_period_s, "s", {0.0, 1.0, true, false},
                       "Control period T_c (1 kHz on the paper's xPC target)."),
      HYDROSTEER_FIELD(reference_relative_tolerance, "1", {1.0e-14, 1.0e-2},
                       "Relative tolerance of the CVODE reference integrator (cvode only)."),
      HYDROSTEER_FIELD(initial_position_m, "m", sim::limits::kLength,
                       "Piston position at rest at t = 0 (chambers at p_s/2); must lie inside the "
                       "stroke."),
      HYDROSTEER_FIELD(plant_substeps, "1", 1, 10000,
                       "Plant integration steps N per control period (plant step h = T_c / N); "
                       "the minimum when adaptive_substeps is on."),
      HYDROSTEER_FIELD(max_plant_substeps, "1", 1, 10000,
                       "Upper bound of the adaptive sub-step count."),
      HYDROSTEER_FIELD(integrator, {"rk4", "euler", "cvode"},
                       "Plant integrator: 'rk4' (fixed step, default), 'euler' (first order, for "
                       "convergence studies), 'cvode' (SUNDIALS BDF, the accuracy reference)."),
      HYDROSTEER_FIELD(adaptive_substeps,
                       "Raise the sub-step count in periods whose stiffest mode needs it for "
                       "RK4 stability (the pressures with the piston near an end stop and the "
                       "valve open; a fast, e.g. overdamped, spool in every period); see "
                       "docs/model.md."),
  };
};

}  // namespace hydrosteer
