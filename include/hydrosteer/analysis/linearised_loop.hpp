#pragma once
/// \file
/// The linearised loop as a discrete state-space model, for export (MATLAB/Octave `ss`) and for
/// its Bode response beside the nonlinear one (analysis/frequency_response.hpp).
///
/// The model is the sampled-loop analysis' one-period map (analysis/sampled_loop.hpp) written
/// as a state-space system with the control period as its sample time:
///
///     z_k+1 = A z_k + B w_k,      y_k = C z_k + D w_k
///
/// z = the loop's coordinates (plant, sensor memory, controller; inert ones dropped), named by
/// analysis::loop_state_names. Two systems are exported per operating point:
///   - `closed_loop`: A = J = dF/dz. Inputs w (columns of B, D), as far as they were
///     linearised: "command_offset_V" (added to the held voltage; B column b), and at a rest
///     point also the reference sample the controller reads, "reference_position_m",
///     "reference_velocity_m_per_s", "reference_acceleration_m_per_s2", "reference_jerk_m_per_s3",
///     and the external force over the period as its Taylor polynomial
///     F(t_k + tau) = F + F' tau + F'' tau^2/2 + F''' tau^3/6, "force_N", "force_rate_N_per_s",
///     "force_second_derivative_N_per_s2", "force_third_derivative_N_per_s3". Outputs y: "position_m", "velocity_m_per_s", "spool_position_m"
///     (the true plant states at t_k) and "command_V" (the controller's command after the D/A,
///     c z + the reference's direct feedthrough).
///   - `open_loop_at_command`: the loop broken at the command, A - b c, input b, output -c,
///     so that its transfer function L(z) = -c (zI - A + b c)^-1 b is the loop gain in the
///     negative-feedback convention of MATLAB's and Octave's `margin`: the loop with a gain K
///     in the command is stable iff 1 + K L has its zeros inside the unit circle, which is
///     rho(A + K b c) < 1, the gain margin `check gains` reports.
///
/// A sinusoidal reference r = Re{R e^{jwt}} is seen by the controller as the sample with its
/// analytic derivatives (jw)^i R, so the tracking response is
///     H(w) = C (e^{jwT} I - A)^-1 (sum_i (jw)^i B_ri) + sum_i (jw)^i D_ri
/// (`reference_response`); a sinusoidal force the same with sum_i (jw)^i B_Fi, whose
/// truncation leaves (wT)^4 / 120 of the force within a period (`force_response`).
///
/// The coordinates are physical (m, Pa, ...): entries span 1e-18 to 1e9. Every evaluation here
/// first balances the model by a diagonal similarity of powers of two (exact: the transfer
/// function does not change); a client should do the same (MATLAB's `prescale`/`ssbal`).

#include <complex>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hydrosteer/analysis/sampled_loop.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/sim/assembly.hpp"

namespace hydrosteer::analysis {

/// x_k+1 = A x_k + B u_k, y_k = C x_k + D u_k, sample time Ts.
struct StateSpaceModel {
  double sample_time_s = 0.0;
  Eigen::MatrixXd a, b, c, d;
  std::vector<std::string> state_names, input_names, output_names;

  [[nodiscard]] Eigen::Index input_index(std::string_view name) const;   ///< -1: none
  [[nodiscard]] Eigen::Index output_index(std::string_view name) const;  ///< -1: none
  /// C (e^{j 2 pi f Ts} I - A)^-1 B + D, every output by every input.
  [[nodiscard]] Eigen::MatrixXcd response(double frequency_Hz) const;
  /// The same model in coordinates balanced by powers of two (x = S x_b, S diagonal):
  /// A_b = S^-1 A S, B_b = S^-1 B, C_b = C S; the state names are kept.
  [[nodiscard]] StateSpaceModel balanced() const;
};

/// Diagonal of S (powers of two) that balances `a` (Parlett & Reinsch; see sampled_loop.cpp):
/// S^-1 a S has rows and columns of similar norms.
[[nodiscard]] Eigen::VectorXd balancing_scale(const Eigen::MatrixXd& a);

struct LinearisedLoop {
  bool linearised = false;
  std::string not_linearised_reason;
  std::int64_t tick = 0;   ///< the operating point: just before this tick
  double time_s = 0.0;
  std::string operating_point;     ///< what the point is ("rest at the centre", "check gains' worst point")
  std::string held_switching;      ///< a discontinuous term held while differencing, if any
  bool command_saturated = false;
  /// worst_margin_loop: the sampled-loop analysis' upper gain margin at this point (the number
  /// `check gains` prints), dB; NaN otherwise.
  double gain_margin_dB = std::numeric_limits<double>::quiet_NaN();
  StateSpaceModel closed_loop;
  StateSpaceModel open_loop_at_command;
};

/// The tracking response from the reference's columns (see the file comment) to `output`.
[[nodiscard]] std::complex<double> reference_response(const StateSpaceModel& model,
                                                      std::string_view output,
                                                      double frequency_Hz);
/// The response from the force's columns (F, F', F'', F''') to `output`.
[[nodiscard]] std::complex<double> force_response(const StateSpaceModel& model,
                                                  std::string_view output, double frequency_Hz);
/// The response from the held voltage ("command_offset_V") to `output`.
[[nodiscard]] std::complex<double> command_response(const StateSpaceModel& model,
                                                    std::string_view output,
                                                    double frequency_Hz);

/// The two systems of a kept Jacobian (sampled-loop analysis with keep_jacobians): the input
/// is the command offset only.
[[nodiscard]] LinearisedLoop linearised_loop(const KeptJacobian& jacobian, double control_period_s);

/// The kept Jacobian of the analysis' point with the smallest upper gain margin among the
/// stable, unsaturated points: the point whose margin `check gains` prints (the analysis must
/// have run with keep_jacobians). Not linearised, with the reason, when there is none.
[[nodiscard]] LinearisedLoop worst_margin_loop(const SampledLoopAnalysis& analysis);

/// Classical margins of a SISO loop gain L (negative-feedback convention, discrete, the
/// `open_loop_at_command` system), from L(e^{jwT}) on (0, pi/T]: the phase crossovers (Im L = 0,
/// Re L < 0) and the gain crossovers (|L| = 1), each found on a grid of `grid_points` log-spaced
/// frequencies and refined by bisection.
struct LoopMargins {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  /// -20 log10 |L| at the phase crossover that limits an increase of the gain: the one with the
  /// largest |L| below 1 (+inf: none). As Octave's and MATLAB's `margin` (and check gains' upper
  /// margin: 1 + K L = 0 is rho(A + K b c) = 1).
  double gain_margin_dB = kNaN;
  double phase_crossover_Hz = kNaN;
  /// 180 + arg L (arg in (-180, 180], so the margin lies in (0, 360]) at the gain crossover
  /// where it is smallest, Octave's `margin` convention (degrees; NaN: no gain crossover).
  double phase_margin_deg = kNaN;
  double gain_crossover_Hz = kNaN;
};
[[nodiscard]] LoopMargins loop_margins(const StateSpaceModel& open_loop, int grid_points = 20000);

struct RestLinearisationSettings {
  double settle_s = 0.5;          ///< the rest point is the loop's state after this long at r = 0
  double relative_step = 1.0e-6;  ///< finite-difference steps, relative to each coordinate's scale
  /// The loop is at rest if the piston moves by at most rest_tolerance times the half stroke
  /// (0.8 um on the paper's rig, a tenth of its 16-bit A/D step) over the last rest_window_s
  /// before the operating point; otherwise there is no linearisation (the reason says why).
  double rest_window_s = 0.1;
  double rest_tolerance = 1.0e-5;
  /// Each coordinate's scale is its largest magnitude along a noise-free run of this long ...
  double scale_run_s = 1.0;
  /// ... tracking a sine of this fraction of the half stroke at `scale_frequency_Hz` (open
  /// loop: a voltage of this fraction of the valve's range), so that every coordinate moves.
  double scale_amplitude = 0.01;
  double scale_frequency_Hz = 2.0;
};

/// The loop linearised at rest: the noise-free scenario with the reference held at its initial
/// position (simulation.initial_position_m) and no external force, after settle_s, with every
/// input column above. `config` is the controller; absent
/// (nullptr), the open loop: the held voltage is the input and the command row is zero.
/// Not linearised (with the reason) for a controller without state or a sliding-mode
/// differentiator, as analyse_sampled_loop. Throws std::invalid_argument for rejected gains.
[[nodiscard]] LinearisedLoop linearise_at_rest(const sim::Assembly& experiment,
                                               const control::ControllerConfig* config,
                                               const RestLinearisationSettings& settings = {});

}  // namespace hydrosteer::analysis
