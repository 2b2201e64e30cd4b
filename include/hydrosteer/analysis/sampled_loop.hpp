#pragma once
/// \file
/// Sampled-loop analysis: what decides the stability of the loop as it runs, rather than the
/// continuous-time Lyapunov argument of the paper (Section 3.3; control/stability_certificate).
///
/// The object linearised is the ONE-CONTROL-PERIOD map of the actual code, z_k -> z_k+1, with
///   z = [plant state (6: x, v, p1, p2, spool position and velocity)
///        | the sensor chain's memory (delay lines, low-pass states: sim::Sensors::read_memory)
///        | the controller's memory (control/controller_state.hpp)],
/// and one evaluation of the map is exactly one tick of a sim::Stepper placed at (k, x):
/// sample (sensors with their delay), controller update, D/A (actuate), advance (the same
/// integrator and sub-steps, the zero-order-held voltage, the valve's spool states when it is
/// dynamic). No plant or controller equation is re-derived here. Noise and quantisation are switched off (the
/// scenario is copied with noise_std = 0 and adc/dac bits = 0); ranges, offsets, delays, low-pass
/// filters, saturation and the external force stay.
///
/// The operating points are instants of a noise-free run of the scenario (`operating_points`
/// instants spread evenly over the run), with the true plant state, the sensor memory and the
/// controller state of that run. At each, the Jacobian J = dF/dz is taken by central
/// differences, together with b = dF/du (the held voltage) and c = du/dz (the command), so that
/// J = A + b c with A the loop opened at the command. From them:
///   - the spectral radius rho(J) of the frozen Jacobian (the loop is locally contracting
///     when < 1);
///   - the gain margin: the interval of a scalar gain K on the command, J(K) = A + K b c, around
///     K = 1 with rho < 1, found by a geometric scan and bisection, in dB (upper > 0, lower < 0);
///   - the delay margin: the largest number m of whole control periods by which the command can
///     be delayed further (A and b with a chain of m held commands) keeping rho < 1, also in s.
/// Coordinates that the map leaves exactly unchanged and that nothing reads (a state of the
/// estimator mode not selected, an integrator with zero gain) are dropped first: they would
/// add an eigenvalue of exactly 1 that no configuration of the loop has.
///
/// Discontinuous terms: a controller's exact sgn (ABSMC-DO's eps sgn(s), eq. 19) is held at its
/// operating-point value while differencing (control::SwitchingHoldable); the result says so,
/// and the term's effect is bounded separately (analysis/gain_certificate.hpp).
///
/// Caveat, printed with every result: this is a frozen-time linearisation of a time-varying,
/// nonlinear loop. rho < 1 at every point is necessary for the loop to be locally stable along
/// the reference but not sufficient (a slowly varying loop with rho < 1 everywhere is stable;
/// one that varies as fast as its own dynamics need not be), and it says nothing about large
/// errors, saturation transients or the switching term's chattering.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/control/controller_state.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::analysis {

struct SampledLoopSettings {
  int operating_points = 30;       ///< instants of the noise-free run, evenly spread
  double relative_step = 1.0e-6;   ///< finite-difference step, relative to each coordinate's scale
  double max_gain = 1000.0;        ///< the gain scan stops at K = max_gain and 1/max_gain (+-60 dB)
  int max_added_delay_periods = 20;  ///< the delay scan stops here
  /// Keep each point's Jacobian (after dropping inert coordinates) in the result, for an
  /// export of the linearised loop (analysis/linearised_loop.hpp).
  bool keep_jacobians = false;
};

/// The linearised one-period map at one operating point (after dropping inert coordinates).
struct LoopJacobian {
  Eigen::MatrixXd j;       ///< dF/dz, closed loop
  Eigen::VectorXd b;       ///< dF/du, u the held voltage
  Eigen::RowVectorXd c;    ///< du/dz, u the controller's command after the D/A
};

/// Spectral radius (largest eigenvalue modulus) of a square matrix; 0 for an empty one.
[[nodiscard]] double spectral_radius(const Eigen::MatrixXd& m);
/// rho(A + K b c), A = j - b c: the loop with a gain K between the controller and the valve.
[[nodiscard]] double spectral_radius_with_gain(const LoopJacobian& loop, double gain);
/// rho of the loop with the command delayed by m more periods (m held commands as states).
[[nodiscard]] double spectral_radius_with_delay(const LoopJacobian& loop, int added_periods);
/// Removes the coordinates that the map keeps exactly and that nothing reads (see above).
/// `kept` receives the indices of the coordinates that remain, in order.
[[nodiscard]] LoopJacobian drop_inert_coordinates(const LoopJacobian& loop,
                                                  std::size_t* dropped = nullptr,
                                                  std::vector<Eigen::Index>* kept = nullptr);

/// Names of the loop's coordinates z (see the file comment): the six plant states with their
/// units, then "sensor_memory_<i>" and "controller_state_<i>" (their meaning is the sensor
/// chain's and the controller's: sim::Sensors::read_memory, control/controller_state.hpp).
[[nodiscard]] std::vector<std::string> loop_state_names(std::size_t sensor_states,
                                                        std::size_t controller_states);

struct OperatingPointResult {
  std::int64_t tick = 0;
  double time_s = 0.0;
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
  /// 20 log10 of the smallest K > 1 with rho >= 1 (+inf: none up to max_gain); NaN when the
  /// point is unstable at K = 1.
  double gain_margin_upper_dB = std::numeric_limits<double>::quiet_NaN();
  /// 20 log10 of the largest K < 1 with rho >= 1 (-inf: none down to 1/max_gain); NaN as above.
  double gain_margin_lower_dB = std::numeric_limits<double>::quiet_NaN();
  /// Largest added delay, whole periods, keeping rho < 1 (max_added_delay_periods: at least
  /// that); -1 when the point is unstable without added delay.
  int delay_margin_periods = -1;
  bool command_saturated = false;  ///< the command was at its limit (the loop is open there)
};

/// One point's linearisation, kept with SampledLoopSettings::keep_jacobians.
struct KeptJacobian {
  LoopJacobian loop;                   ///< after dropping inert coordinates
  std::vector<std::string> state_names;  ///< of the kept coordinates (loop_state_names)
};

struct SampledLoopAnalysis {
  bool analysed = false;
  std::string not_analysed_reason;  ///< why not, when !analysed
  double control_period_s = 0.0;
  /// The position channel's delay, in periods (delay_samples + delay_s / T: may be fractional).
  double sensor_delay_periods = 0.0;
  double actuator_delay_periods = 0.0;  ///< the actuator's delay_s / T
  bool dynamic_valve = false;
  std::size_t plant_states = 0, sensor_states = 0, controller_states = 0, inert_states = 0;
  /// Coordinates held as parameters of the frozen map (largest count over the points): the
  /// controller's adaptive estimates (its kAdaptiveStates, e.g. ARC-LESO's theta^, delta^,
  /// F^) and every coordinate the map keeps constant that still enters the loop (an estimate
  /// switched off). A frozen-parameter linearisation; inert coordinates are not counted here.
  std::size_t frozen_parameter_states = 0;
  /// Held discontinuous term, e.g. "eps sgn(s) (eq. 19)"; empty when none was held.
  std::string held_switching;
  sim::RunStatus run_status = sim::RunStatus::kCompleted;  ///< of the noise-free run
  double run_stop_time_s = 0.0;
  std::vector<OperatingPointResult> points;
  std::vector<KeptJacobian> jacobians;  ///< per point, with keep_jacobians (else empty)
  // Worst case over the points.
  double worst_spectral_radius = std::numeric_limits<double>::quiet_NaN();
  double worst_time_s = std::numeric_limits<double>::quiet_NaN();
  double min_gain_margin_upper_dB = std::numeric_limits<double>::quiet_NaN();
  double max_gain_margin_lower_dB = std::numeric_limits<double>::quiet_NaN();
  int min_delay_margin_periods = -1;
  int max_added_delay_periods = 0;
  std::size_t unstable_points = 0;
  /// Points where the command was at its limit: the loop is open there, so they say nothing
  /// about the feedback and are left out of the worst case (and counted here).
  std::size_t saturated_points = 0;
  /// Every unsaturated point has rho < 1, there is one, and the noise-free run completed.
  [[nodiscard]] bool stable() const noexcept {
    return analysed && points.size() > saturated_points && unstable_points == 0 &&
           run_status == sim::RunStatus::kCompleted;
  }
};

/// The caveat printed with every result (see the file comment).
inline constexpr std::string_view kFrozenTimeCaveat =
    "frozen-time linearisation of a time-varying nonlinear loop: rho < 1 at every point is "
    "necessary for local stability along the reference, not sufficient; it says nothing about "
    "large errors, saturation transients or chattering of a held switching term";

/// The scenario as the analysis sees it: measurement noise, A/D and D/A quantisation off.
[[nodiscard]] sim::Scenario noise_free(sim::Scenario scenario);

/// Runs the analysis for `config` on `experiment` (its noise-free copy is built here). A
/// controller without control::ControllerWithState, a configuration with a sliding-mode
/// differentiator (its sgn is not held) or an open-loop scenario give analysed = false with the
/// reason. Throws std::invalid_argument for gains the controller rejects.
[[nodiscard]] SampledLoopAnalysis analyse_sampled_loop(const sim::Assembly& experiment,
                                                       const control::ControllerConfig& config,
                                                       const SampledLoopSettings& settings = {});

/// The one-period map of the loop around a concrete controller, on a noise-free assembly
/// (public for the tests, which check it against simulated perturbations).
template <control::ControllerWithState C>
class SampledLoopMap {
 public:
  static constexpr std::size_t kPlantStates = 6;

  SampledLoopMap(const sim::Assembly& noise_free_experiment, C controller)
      : SampledLoopMap(noise_free_experiment.simulator(), std::move(controller)) {}
  /// The map of a simulator built elsewhere (e.g. with a disturbance of its own, to difference
  /// the loop with respect to the external force).
  SampledLoopMap(sim::Simulator simulator, C controller)
      : simulator_(std::move(simulator)), controller_(std::move(controller)) {
    simulator_.require_control_period(controller_.control_period_s());
    sensor_memory_.resize(simulator_.sensor_memory_size());
  }

  [[nodiscard]] std::size_t size() const noexcept {
    return kPlantStates + sensor_memory_.size() + C::kStateSize;
  }
  [[nodiscard]] std::size_t sensor_states() const noexcept { return sensor_memory_.size(); }
  [[nodiscard]] sim::Simulator& simulator() noexcept { return simulator_; }
  [[nodiscard]] C& controller() noexcept { return controller_; }

  /// The flat state z of the loop (see the file comment).
  using State = std::vector<double>;

  /// z from the parts of a running loop (plant state, the simulator's sensor memory before
  /// tick k, the controller's state).
  [[nodiscard]] State pack(const model::PlantState& x, const sim::Simulator& simulator,
                           const C& controller) const {
    // Built by insertion: GCC 12 flags an indexed store into a vector whose size it cannot
    // prove non-zero (-Wnull-dereference).
    State z(x.data(), x.data() + kPlantStates);
    z.resize(size(), 0.0);
    simulator.read_sensor_memory(std::span<double>(z).subspan(kPlantStates, sensor_memory_.size()));
    if constexpr (C::kStateSize > 0) {  // std::array<T, 0>'s data() is null
      const auto cs = controller.state();
      std::copy(cs.begin(), cs.end(), z.begin() + static_cast<std::ptrdiff_t>(controller_offset()));
    }
    return z;
  }

  struct Step {
    State next;
    double command_V = 0.0;  ///< after the D/A stage, before input_offset_V
    bool saturated = false;
    bool ok = true;          ///< no controller fault, plant step completed
  };
  /// Small-signal inputs added to one tick: to the held voltage (b is differenced with it) and
  /// to the reference sample the controller reads (the reference's input columns).
  struct InputOffset {
    double voltage_V = 0.0;
    control::ReferenceSample reference{};
  };
  /// One tick k from z: sample, update, D/A, then the plant step with the held voltage plus
  /// `input_offset_V` (the small-signal input b is differenced with it).
  [[nodiscard]] Step advance(std::int64_t k, const State& z, double input_offset_V = 0.0) {
    return advance(k, z, InputOffset{input_offset_V, {}});
  }
  /// The same with offsets on the voltage and on the reference sample.
  [[nodiscard]] Step advance(std::int64_t k, const State& z, const InputOffset& offset) {
    model::PlantState x;
    for (std::size_t i = 0; i < kPlantStates; ++i) x[static_cast<Eigen::Index>(i)] = z[i];
    simulator_.write_sensor_memory(
        std::span<const double>(z).subspan(kPlantStates, sensor_memory_.size()));
    if constexpr (C::kStateSize > 0) {
      std::array<double, C::kStateSize> cs{};
      std::copy(z.begin() + static_cast<std::ptrdiff_t>(controller_offset()), z.end(), cs.begin());
      controller_.set_state(cs);
    }
    sim::Stepper stepper(simulator_, k, x);
    const sim::Simulator::Sample s = stepper.sample();
    control::ReferenceSample reference = s.reference;
    reference.position_m += offset.reference.position_m;
    reference.velocity_m_per_s += offset.reference.velocity_m_per_s;
    reference.acceleration_m_per_s2 += offset.reference.acceleration_m_per_s2;
    reference.jerk_m_per_s3 += offset.reference.jerk_m_per_s3;
    const control::Command command = controller_.update(s.measurement, reference);
    Step out;
    out.command_V = stepper.actuate(command.voltage_V);
    out.saturated = command.saturated;
    out.ok = command.fault == control::Fault::kNone;
    stepper.hold(out.command_V + offset.voltage_V);
    out.ok = stepper.advance() == sim::RunStatus::kCompleted && out.ok;
    out.next = pack(stepper.state(), simulator_, controller_);
    return out;
  }

  /// J, b, c at (k, z) by central differences with per-coordinate steps `steps` (and
  /// `input_step_V` for b); the switching term held at its value in the unperturbed tick.
  /// `held` reports whether there was one to hold.
  [[nodiscard]] LoopJacobian jacobian(std::int64_t k, const State& z, const State& steps,
                                      double input_step_V, bool* held = nullptr,
                                      bool* saturated = nullptr) {
    const Step centre = advance(k, z);  // records the switching term's operating-point value
    bool holding = false;
    if constexpr (control::SwitchingHoldable<C>) holding = controller_.hold_switching(true);
    if (held != nullptr) *held = holding;
    if (saturated != nullptr) *saturated = centre.saturated;
    const std::size_t n = size();
    const auto en = static_cast<Eigen::Index>(n);
    LoopJacobian loop{Eigen::MatrixXd(en, en), Eigen::VectorXd(en), Eigen::RowVectorXd(en)};
    const auto difference = [n](const State& up, const State& down, double width,
                                auto&& column) {
      for (std::size_t r = 0; r < n; ++r) column(static_cast<Eigen::Index>(r)) = (up[r] - down[r]) / width;
    };
    for (std::size_t i = 0; i < n; ++i) {
      State plus = z, minus = z;
      plus[i] += steps[i];
      minus[i] -= steps[i];
      const Step up = advance(k, plus);
      const Step down = advance(k, minus);
      const double width = plus[i] - minus[i];  // the step as represented
      const auto col = static_cast<Eigen::Index>(i);
      difference(up.next, down.next, width, [&](Eigen::Index r) -> double& { return loop.j(r, col); });
      loop.c[col] = (up.command_V - down.command_V) / width;
    }
    const Step up = advance(k, z, input_step_V);
    const Step down = advance(k, z, -input_step_V);
    difference(up.next, down.next, 2.0 * input_step_V, [&](Eigen::Index r) -> double& { return loop.b[r]; });
    if constexpr (control::SwitchingHoldable<C>) (void)controller_.hold_switching(false);
    return loop;
  }

 private:
  [[nodiscard]] std::size_t controller_offset() const noexcept {
    return kPlantStates + sensor_memory_.size();
  }

  sim::Simulator simulator_;
  C controller_;
  std::vector<double> sensor_memory_;
};

}  // namespace hydrosteer::analysis
