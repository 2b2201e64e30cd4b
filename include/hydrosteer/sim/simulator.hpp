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
///      project the state (cavitation, spool travel) after each sub-step
///   7. check the state: a non-finite or diverging state stops the run, reporting the time and
///      the state; what was recorded so far is kept
/// After the last period the final instant t_K = duration is sampled and recorded (1-5) too.

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/parameter_limits.hpp"
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>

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
  /// Raise N in a period whose linearised pressure dynamics need it for RK4 stability:
  /// N_k = clamp(ceil(T_c * lambda_max / 2.5), plant_substeps, max_plant_substeps), with
  /// lambda_max = Plant::pressure_stiffness_bound_per_s at t_k (open edges at zero drop). A centred
  /// piston keeps N_k = plant_substeps; a piston stalled on an end stop with the valve open gets
  /// about 18 (docs/model.md, "Integration step").
  bool adaptive_substeps = true;
  int max_plant_substeps = 64;  ///< upper bound of the adaptive N_k
  PlantIntegrator integrator = PlantIntegrator::kRk4;
  double reference_relative_tolerance = 1.0e-10;  ///< CVODE only
  double initial_position_m = 0.0;   ///< the piston starts at rest here, chambers at p_s/2
};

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

enum class RunStatus { kCompleted, kNonFiniteState, kDiverged, kIntegratorFailure };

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

  // --- a run as a sequence of ticks ------------------------------------------------------
  // `run` is begin_run, then advance_run until it returns false; advance_run is observe_tick
  // (steps 1-5) then finish_tick (steps 6-7). A loop that steps several runs in lockstep
  // (analysis::run_lockstep) calls the same functions, with the plant steps of its runs done
  // together by step_lockstep, so each of its runs is bit-identical to `run`.

  /// A run in progress.
  struct RunCursor {
    model::PlantState state;
    RunResult result;
    std::int64_t next_tick = 0;   ///< k of the tick observe_tick does next
    double held_voltage_V = 0.0;  ///< u_k of the tick observe_tick did last
    bool finished = false;
  };
  /// What `run` does before its first tick: checks the controller's period (throws
  /// std::invalid_argument), resets the controller, starts the plant and the sensors.
  template <control::ControllerLike C>
  [[nodiscard]] RunCursor begin_run(C& controller);
  /// Steps 1-5 of the cursor's tick k. Returns false when k was the last instant (the run is
  /// then over: `cursor.finished`, `cursor.result` is what `run` returns), true when the
  /// plant step of the tick (finish_tick, or step_lockstep then conclude_tick) comes next.
  template <control::ControllerLike C, class Observer>
  bool observe_tick(RunCursor& cursor, C& controller, Observer& observer);
  /// Steps 6-7 of the tick observe_tick began. Returns false when the run stops there.
  bool finish_tick(RunCursor& cursor) noexcept {
    return conclude_tick(cursor, step(cursor.state, cursor.next_tick, cursor.held_voltage_V));
  }
  /// Records the outcome of steps 6-7 (what `step` returned for the cursor's state) and moves
  /// the cursor to the next tick. Returns false when the run stops there.
  bool conclude_tick(RunCursor& cursor, RunStatus status) noexcept;
  /// One whole tick: observe_tick, then finish_tick. Allocates nothing (with an observer that
  /// allocates nothing).
  template <control::ControllerLike C, class Observer>
  bool advance_run(RunCursor& cursor, C& controller, Observer& observer) {
    return observe_tick(cursor, controller, observer) && finish_tick(cursor);
  }
  /// `step` of each simulator for its cursor's tick (the cursors' held voltages), statuses[i]
  /// for simulators[i]: the RK4 sub-steps of all the runs are taken stage by stage together,
  /// so the dependency chains of the independent runs overlap on the core. Bit-identical to
  /// calling simulators[i]->step(...) one by one. At most kMaxLockstepRuns runs (more: each
  /// steps alone); no allocation.
  static constexpr std::size_t kMaxLockstepRuns = 16;
  static void step_lockstep(std::span<Simulator* const> simulators,
                            std::span<RunCursor* const> cursors,
                            std::span<RunStatus> statuses) noexcept;

  /// Throws std::invalid_argument unless `controller_period_s` is this simulator's control
  /// period T_c (to a relative 1e-9: the same configured value, whatever its rounding path).
  /// `run` calls it; a loop that steps the plant from outside calls it once before starting.
  void require_control_period(double controller_period_s) const;

  // --- stepping from outside -------------------------------------------------------------
  // `run` is written with these three calls, so a loop that drives the plant tick by tick from
  // outside (the real-time runtime's sim backend, the HIL plant server) steps it exactly as
  // `run` does, bit for bit: start(), then per tick k: sample(k) -> update -> actuate ->
  // step(k) (no step after the last instant).

  /// What the plant side produces at instant k (steps 1-2 of a tick).
  struct Sample {
    double time_s;
    ForceSample disturbance;
    double acceleration_m_per_s2;  ///< true acceleration with the spool as it stands
    control::Measurement measurement;
    control::ReferenceSample reference;
  };

  /// The initial state of a run (rest at the initial position, constrained); re-seeds the
  /// sensors so every run from start() sees the same noise.
  [[nodiscard]] model::PlantState start() noexcept;
  /// Steps 1-2 of tick k on the true state: sensors and reference at t_k = k T_c.
  [[nodiscard]] Sample sample(std::int64_t k, const model::PlantState& state) noexcept;
  /// Step 4: the D/A stage (saturate, quantise) applied to a controller's command.
  [[nodiscard]] double actuate_command(double command_V) const noexcept {
    return actuate(command_V, actuator_);
  }
  /// Steps 6-7: hold `voltage_V` over [t_k, t_k+1] and check the new state. kCompleted when
  /// the state is good; otherwise why the run must stop (`state` is then the offending one).
  [[nodiscard]] RunStatus step(model::PlantState& state, std::int64_t k,
                               double voltage_V) noexcept;

  /// Advances the plant over one control period [t_k, t_k+1] with the held voltage.
  /// Public so open-loop tools and tests can drive the plant exactly as the loop does.
  [[nodiscard]] bool advance_plant(model::PlantState& state, std::int64_t k,
                                   double voltage_V) noexcept;

  /// The sensor chain's memory (delay lines, low-pass states; Sensors::read_memory), which the
  /// sampled-loop analysis (analysis/sampled_loop.hpp) treats as part of the loop's state.
  [[nodiscard]] std::size_t sensor_memory_size() const noexcept { return sensors_.memory_size(); }
  void read_sensor_memory(std::span<double> out) const noexcept { sensors_.read_memory(out); }
  void write_sensor_memory(std::span<const double> in) noexcept { sensors_.write_memory(in); }

  /// Sub-steps used for the period starting in `state` with the held voltage (N_k above).
  [[nodiscard]] int substeps_for(const model::PlantState& state, double voltage_V) const noexcept;

 private:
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
  SimulationSettings settings_;
  DivergenceLimits limits_;
  std::int64_t periods_;
  std::unique_ptr<ReferenceIntegrator> reference_integrator_;  ///< set when integrator is kCvode
};

template <control::ControllerLike C>
Simulator::RunCursor Simulator::begin_run(C& controller) {
  require_control_period(controller.control_period_s());
  controller.reset();
  RunCursor cursor;
  cursor.state = start();
  return cursor;
}

template <control::ControllerLike C, class Observer>
bool Simulator::observe_tick(RunCursor& cursor, C& controller, Observer& observer) {
  if (cursor.finished) return false;
  const std::int64_t k = cursor.next_tick;
  const model::PlantState& state = cursor.state;
  const Sample s = sample(k, state);
  const control::Command command = controller.update(s.measurement, s.reference);
  const double voltage = actuate_command(command.voltage_V);
  const auto signals = controller.signals();
  observer.on_tick(TickRecord{k, s.time_s, state, s.acceleration_m_per_s2, s.reference,
                              s.measurement, command, voltage, s.disturbance},
                   std::span<const double>(signals));
  cursor.result.ticks_recorded = k + 1;
  cursor.result.stop_time_s = s.time_s;
  cursor.result.final_state = state;
  cursor.held_voltage_V = voltage;
  if (k >= periods_) {
    cursor.finished = true;
    return false;
  }
  return true;
}

inline bool Simulator::conclude_tick(RunCursor& cursor, RunStatus status) noexcept {
  if (status != RunStatus::kCompleted) {
    cursor.result.status = status;
    // An integrator failure stops at the last good instant; a bad state at the instant it
    // was reached.
    if (status != RunStatus::kIntegratorFailure) {
      cursor.result.stop_time_s =
          static_cast<double>(cursor.next_tick + 1) * settings_.control_period_s;
    }
    cursor.result.final_state = cursor.state;
    cursor.finished = true;
    return false;
  }
  ++cursor.next_tick;
  return true;
}

template <control::ControllerLike C, class Observer>
RunResult Simulator::run(C& controller, Observer& observer) {
  RunCursor cursor = begin_run(controller);
  while (advance_run(cursor, controller, observer)) {
  }
  return cursor.result;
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
                       "Raise the sub-step count in periods whose pressure dynamics need it for "
                       "RK4 stability (piston near an end stop with the valve open); see "
                       "docs/model.md."),
  };
};

}  // namespace hydrosteer
