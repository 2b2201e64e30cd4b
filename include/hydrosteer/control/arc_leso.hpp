#pragma once
/// \file
/// ARC-LESO: hydrosteer's own position controller, designed for the rig as it really is (a
/// 150 rad/s spool, one period of I/O latency, biased pressure sensors, a noisy position
/// sensor). docs/controllers.md, "ARC-LESO", derives it and gives its stability argument.
///
/// Design model: the valve-controlled cylinder as a flow source. Below the hydraulic natural
/// frequency (omega_h = sqrt(4 beta A^2 / (V_t m)) = 765 rad/s for Table 1) the piston
/// velocity follows the load flow, so with the spool position x_v expressed in volts
///   y' = theta b(r) x_v + d,     x_v'' = omega_v^2 (u - x_v) - 2 zeta_v omega_v x_v'
/// with b(r) = K_v sqrt(p_s - sgn(u) p_Ld) / A the nominal velocity gain evaluated at the
/// DESIRED load pressure p_Ld = (m r'' + B r' + k_s r) / A (no pressure sensor enters the law:
/// their offsets cannot bias it), theta an unknown gain multiplier in [theta_min, theta_max]
/// and d everything else (leakage, compressibility, friction, external force, model error).
///
/// The command path (control/command_path.hpp) is the law's model of the latency and the
/// spool: the sample is L periods old, the command reaches the valve D_a after it is computed,
/// and the spool is a second-order lag; an adaptive extra lag delta^ (the model velocity is
/// theta^ b (x_v - delta^ x_v')) absorbs what the spool and the latency really are.
///
/// Per period:
///  1. a linear extended-state observer (LESO) of (y, d), bandwidth-parameterised (poles at
///     exp(-omega_o rho T) and exp(-omega_o T / rho); rho = 1: a double pole), corrected with
///     the position sample at the sample's instant;
///  2. a Smith-type prediction of y from the sample's instant to t_k + D_a, when the command
///     about to be computed reaches the valve, through the commands sent since (the model's
///     velocity with theta^ and delta^);
///  3. the command u = (w + (tau_v + delta^) w' + (sigma_v + tau_v delta^ + delta^2) w''
///     + k_p e + k_r tanh(e/eps) - d^) / (theta^ b(r)), with w the desired velocity at the
///     middle of the period the command will be held at the valve (D_a + T/2 ahead) and
///     tau_v = 2 zeta_v / omega_v, sigma_v = 1 / omega_v^2: the feedforward inverts the model
///     lag from the reference's own derivatives (noise-free), the feedback acts on
///     e = r(t_k + D_a) - y^(t_k + D_a);
///  4. theta^ and delta^ adapt with the desired-trajectory regressors w and w' (noise does
///     not enter them): theta^+ = Proj(theta^ + T gamma w d^ / (w_0^2 + w^2)) and
///     delta^+ = Proj(delta^ - T gamma_lag w' d^ / (a_0^2 + w'^2)), so the parts of d^ that
///     are proportional to the commanded velocity and acceleration move into the model;
///  5. the LESO and the spool model are advanced with the command actually applied (saturated).
/// A bad sample (screen() fault) skips the correction only: the observer predicts through it,
/// the last command is held and the event is counted.

#include <array>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <vector>

#include "hydrosteer/control/command_path.hpp"
#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {

/// The defaults describe the DCM rig as it is (Table 1's 150 rad/s spool, the xPC target's
/// one-period A/D-compute-D/A latency); on the paper's idealised plant (static valve, no delay)
/// set spool_bandwidth_rad_per_s = 0 and latency_periods = 0.
struct ArcLesoGains {
  static constexpr std::string_view kTypeName = "arc-leso";
  /// Largest latency the Smith prediction holds commands for (the history is a fixed array).
  static constexpr int kMaxLatencyPeriods = 4;
  double position_gain_per_s = 60.0;             ///< k_p
  double observer_bandwidth_rad_per_s = 200.0;   ///< omega_o: geometric mean of the LESO poles
  /// rho: the LESO's poles sit at exp(-omega_o rho T) and exp(-omega_o T / rho); 1 (the
  /// default): a double pole at exp(-omega_o T). rho >> 1 takes the sample nearly as the
  /// position (l1 -> 1) and lets the disturbance follow the innovation at omega_o / rho
  /// (docs/controllers.md, "Made robust", part 9).
  double observer_pole_ratio = 1.0;
  double robust_gain_m_per_s = 0.0;              ///< k_r of the smooth robust term
  double robust_width_m = 1.0e-4;                ///< eps of tanh(e / eps)
  double adaptation_rate_per_s = 2.0;            ///< gamma
  double adaptation_velocity_m_per_s = 0.02;     ///< w_0, normalises the regressor
  double min_gain_ratio = 0.5;                   ///< theta_min
  double max_gain_ratio = 1.5;                   ///< theta_max
  double min_radicand_fraction = 0.05;           ///< floor of (p_s - sgn(u) p_Ld) / p_s
  double output_limit_V = 10.0;
  /// The spool lag the law inverts: natural frequency (Table 1: 150 rad/s; 0: static valve)
  /// and damping ratio. The law's own design data, independent of the design plant's
  /// `valve.dynamics` switch (which only says how a plant is simulated).
  double spool_bandwidth_rad_per_s = 150.0;
  double spool_damping_ratio = 0.7;
  /// D_a: from the command's instant to the valve, s (the computation and D/A side of the
  /// latency; latency_periods is the sensor side).
  double actuator_latency_s = 0.0;
  /// gamma_lag of the extra lag delta^; 0 keeps delta^ = 0 (the model lag as given).
  double lag_adaptation_rate_per_s = 10.0;
  double lag_adaptation_acceleration_m_per_s2 = 0.5;  ///< a_0, normalises the regressor
  double min_extra_lag_s = -0.008;                    ///< delta_min (< 0: less lag)
  double max_extra_lag_s = 0.015;                     ///< delta_max (> 0)
  /// kappa: the observer runs on z = y + kappa c_p p_L (c_p the design plant's oil-column
  /// compliance, p_L the measured load pressure); 0 (the default): on y alone. Off by default:
  /// on the paper's rig (no friction, little damping) the default gains with kappa = 1 ride a
  /// saturated limit cycle (docs/controllers.md, "Made robust", part 3); the realistic and U
  /// protocols switch it on.
  double compliance_gain = 0.0;
  /// omega_p of the filtered load-pressure rate fed forward as kappa c_p p_L'; 0: none.
  double pressure_rate_bandwidth_rad_per_s = 300.0;
  /// w: the flow gain b at w p_L (measured) + (1 - w) p_Ld (desired); 0: desired only.
  double measured_pressure_weight = 1.0;
  /// omega_b: bandwidth of the estimate b^ of the load-pressure transducers' offset, the slow
  /// part of (measured - desired) load pressure, removed from the measured load pressure before
  /// the flow gain and the compliance use it; 0 (the default): no estimate, b^ = 0.
  double pressure_offset_bandwidth_rad_per_s = 0.0;
  /// omega_s: bandwidth of the estimate of the supply pressure from the measured chamber
  /// pressures (p_s^ - p_r = p1 + p2 - 2 p_r: a matched, critically centred valve on a double-rod
  /// cylinder splits the supply symmetrically, p_s - p1 = p2 - p_r), used in the flow gain;
  /// 0 (the default): the design plant's supply pressure.
  double supply_estimate_bandwidth_rad_per_s = 0.0;
  /// omega_f: bandwidth of the Coulomb friction estimate F^ (started at the design plant's),
  /// fitted with the offset to the measured load pressure as p_Ld(r) + b + F^ s(r') / A,
  /// s = tanh(r' / v_f); 0 (the default): no friction model.
  double friction_adaptation_bandwidth_rad_per_s = 0.0;
  double friction_smoothing_velocity_m_per_s = 0.005;  ///< v_f
  /// w_d: the compliance feedforward anticipates the desired load pressure's rate where the
  /// command acts (through the spool lag) instead of only following the measured rate:
  /// kappa c_p (p_L' + w_d (p_Ld'(t + lead + lag) - p_Ld'(t))); 0 (the default): measured only.
  double anticipated_pressure_rate_weight = 0.0;
  /// a: acquisition. The loop starts with a times k_p, omega_o and the two adaptation rates
  /// (gamma, gamma_delta) and narrows them to their own values over the first tau_a
  /// (`acquisition_time_s`) along the quintic smoothstep: a wide loop to pull in the start's
  /// error and to adapt theta^ and delta^, a narrow one to pass less of the position noise
  /// after (a tracking loop's acquisition and tracking bandwidths; docs/controllers.md, "Made
  /// robust", part 10). 1 (the default): the gains as they are from the start.
  double acquisition_gain_ratio = 1.0;
  double acquisition_time_s = 1.0;               ///< tau_a, s
  int latency_periods = 1;                       ///< L: age of the position sample, periods
};

/// Every rule the gains must satisfy (table bounds; theta_min < 1 < theta_max;
/// delta_min <= 0 <= delta_max); empty: valid.
[[nodiscard]] std::vector<FieldError> validate(const ArcLesoGains& gains);
/// The same and, at control period T, a latency the command history holds:
/// L + floor(D_a / T) <= CommandPath::kMaxHistory - 1.
[[nodiscard]] std::vector<FieldError> validate(const ArcLesoGains& gains, double control_period_s);

class ArcLeso {
 public:
  static constexpr std::array<std::string_view, 14> kSignalNames{"e_m",
                                                                 "position_estimate_m",
                                                                 "predicted_position_m",
                                                                 "disturbance_estimate_m_per_s",
                                                                 "gain_estimate",
                                                                 "velocity_gain_m_per_s_V",
                                                                 "feedforward_m_per_s",
                                                                 "feedback_m_per_s",
                                                                 "unsaturated_V",
                                                                 "dropped_samples",
                                                                 "extra_lag_s",
                                                                 "pressure_offset_estimate_Pa",
                                                                 "supply_estimate_Pa",
                                                                 "friction_estimate_N"};

  /// Number of doubles in state(): y^, d^, spool (x_v, x_v'), theta^, delta^, the last command,
  /// the filtered load pressure, the offset estimate b^, the supply estimate, the friction
  /// estimate and the command history.
  static constexpr std::size_t kStateSize = 11 + CommandPath::kMaxHistory;
  /// The state() entries adapted along reference regressors that can vanish or share one
  /// error (theta^ on w, delta^ on w', F^ on s(r')): the sampled-loop analysis holds them as
  /// parameters of its frozen map (analysis/sampled_loop.hpp). The offset and supply
  /// estimates (regressor 1: low-pass filters) stay in it.
  static constexpr std::array<std::size_t, 3> kAdaptiveStates{4, 5, 10};

  /// Validates the gains against their table and `validate`; the nominal plant gives the
  /// flow gain and the load model of p_Ld, the gains the spool model.
  /// Throws std::invalid_argument.
  ArcLeso(const ArcLesoGains& gains, const model::PlantParameters& nominal,
          double control_period_s, const MeasurementRange& range = {});

  void reset() noexcept;
  [[nodiscard]] Command update(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] std::array<double, 14> signals() const noexcept { return signals_; }

  /// Replaces the gains between updates; false (old gains kept) when out of bounds or when the
  /// latencies, the observer's poles (bandwidth, pole ratio) or the spool model (the observer's
  /// discretisation) would change. A step of the observer's gains under noise would also leave
  /// part of the latest noise sample in d^ (docs/controllers.md, "Tried and dropped at the
  /// ninth stop").
  bool set_gains(const ArcLesoGains& gains) noexcept;
  [[nodiscard]] const ArcLesoGains& gains() const noexcept { return gains_; }
  [[nodiscard]] double control_period_s() const noexcept { return period_s_; }
  /// Bad samples seen since reset().
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return dropped_samples_; }

  /// The internal state as a flat vector (sampled-loop analysis, analysis/sampled_loop.hpp).
  [[nodiscard]] std::array<double, kStateSize> state() const noexcept;
  void set_state(const std::array<double, kStateSize>& state) noexcept;

 private:
  using Spool = CommandPath::Spool;
  /// The model's displacement over a stretch the spool moved as `motion` says: theta^ b
  /// (integral - delta^ change) + duration d^, b with the sign of the effective opening.
  [[nodiscard]] double displacement(const CommandPath::Motion& motion, double duration_s,
                                    const ReferenceSample& r) const noexcept;
  void set_filter_coefficients() noexcept;
  /// l1, l2 of the LESO at bandwidth factor omega_o with the gains' pole ratio.
  void set_observer_gains(double factor) noexcept;
  /// The acquisition phase's factor g (R11) on k_p, omega_o and the adaptation rates now: a at
  /// the start, 1 from tau_a on.
  [[nodiscard]] double acquisition_factor() const noexcept;
  [[nodiscard]] double gain_at(double sign_q, const ReferenceSample& r) const noexcept;

  /// c_p(y) = V1 V2 / (A beta (V1 + V2)), m/Pa.
  [[nodiscard]] double compliance(double position_m) const noexcept;
  /// The friction model's regressor s(r') = tanh(r' / v_f) (0 with the model off), and the
  /// desired load pressure's rate with F^ s / A in it, Pa/s.
  [[nodiscard]] double friction_regressor(const ReferenceSample& r) const noexcept;
  [[nodiscard]] double desired_pressure_rate(const ReferenceSample& r) const noexcept;

  ArcLesoGains gains_;
  double period_s_;
  MeasurementRange range_;
  FlowSource flow_;
  CommandPath path_;
  double spool_lead_s_ = 0.0;            ///< tau_v = 2 zeta_v / omega_v (0 for a static valve)
  double spool_lead_s2_ = 0.0;           ///< sigma_v = 1 / omega_v^2
  double observer_gain_position_ = 0.0;  ///< l1 = 1 - p1 p2
  double observer_gain_disturbance_per_s_ = 0.0;  ///< l2 = (1 - p1)(1 - p2) / T
  double observer_factor_ = 1.0;  ///< the bandwidth factor l1 and l2 were computed for

  // State (reset() restores it).
  double position_estimate_m_ = 0.0;         ///< y^ at the sample's instant (prior)
  double disturbance_estimate_m_per_s_ = 0.0;
  Spool spool_;                              ///< spool model at the sample's instant
  double gain_estimate_ = 1.0;               ///< theta^

  double extra_lag_s_ = 0.0;  ///< delta^
  double filtered_load_pressure_Pa_ = 0.0;
  bool pressure_primed_ = false;
  double load_pressure_Pa_ = 0.0;  ///< the flow gain's load pressure this period
  double pressure_alpha_ = 0.0;
  double pressure_offset_Pa_ = 0.0;  ///< b^, the load-pressure transducers' offset estimate
  double offset_alpha_ = 0.0;
  double supply_estimate_Pa_ = 0.0;  ///< p_s^ - p_r
  double supply_alpha_ = 0.0;
  double friction_estimate_N_ = 0.0;  ///< F^
  double initial_friction_N_ = 0.0;
  double friction_alpha_ = 0.0;
  model::CylinderParameters cylinder_{};
  double bulk_modulus_Pa_ = 0.0;
  double last_command_V_ = 0.0;
  double last_velocity_gain_ = 0.0;  ///< theta^ b used for the last command, m/(s V)
  bool initialised_ = false;
  /// Periods since the loop started (the acquisition phase's clock: time = periods T).
  std::int64_t periods_since_start_ = 0;
  std::int64_t dropped_samples_ = 0;
  std::array<double, 14> signals_{};
};

}  // namespace hydrosteer::control

namespace hydrosteer {

template <>
struct Describe<control::ArcLesoGains> {
  using S = control::ArcLesoGains;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(position_gain_per_s, "1/s", kPositive,
                       "Feedback gain k_p on the predicted position error: the loop's crossover."),
      HYDROSTEER_FIELD(observer_bandwidth_rad_per_s, "rad/s", kPositive,
                       "LESO bandwidth omega_o: the (position, disturbance) observer's double "
                       "pole sits at exp(-omega_o T) (with observer_pole_ratio rho: the "
                       "geometric mean of its poles exp(-omega_o rho T), exp(-omega_o T / rho))."),
      HYDROSTEER_FIELD(observer_pole_ratio, "1", {1.0, 1.0e3},
                       "rho: the LESO's poles at exp(-omega_o rho T) and exp(-omega_o T / rho); 1: "
                       "a double pole. rho >> 1: the sample is taken nearly as the position, the "
                       "disturbance estimate follows the innovation at omega_o / rho."),
      HYDROSTEER_FIELD(robust_gain_m_per_s, "m/s", kNonNegative,
                       "Amplitude k_r of the smooth robust term k_r tanh(e / eps); 0 disables "
                       "it."),
      HYDROSTEER_FIELD(robust_width_m, "m", kPositive,
                       "Width eps of the robust term's tanh(e / eps)."),
      HYDROSTEER_FIELD(adaptation_rate_per_s, "1/s", kNonNegative,
                       "Adaptation rate gamma of the velocity-gain multiplier theta; 0 keeps "
                       "theta = 1."),
      HYDROSTEER_FIELD(adaptation_velocity_m_per_s, "m/s", kPositive,
                       "Normalisation w_0 of the adaptation: theta' = gamma w d^ / (w_0^2 + "
                       "w^2)."),
      HYDROSTEER_FIELD(min_gain_ratio, "1", {0.0, 1.0, true, true},
                       "Lower end theta_min of the projection box of theta (< 1)."),
      HYDROSTEER_FIELD(max_gain_ratio, "1", {1.0, 10.0, true, false},
                       "Upper end theta_max of the projection box of theta (> 1)."),
      HYDROSTEER_FIELD(min_radicand_fraction, "1", {0.0, 1.0, true, false},
                       "Floor of (p_s - sgn(u) p_Ld) / p_s in the velocity gain, keeps 1/b "
                       "finite."),
      HYDROSTEER_FIELD(output_limit_V, "V", kPositive, "Command limit |u| <= output_limit_V."),
      HYDROSTEER_FIELD(spool_bandwidth_rad_per_s, "rad/s", kNonNegative,
                       "Natural frequency of the spool lag the feedforward inverts and the "
                       "observer models (Table 1: 150 rad/s); 0: a static valve."),
      HYDROSTEER_FIELD(spool_damping_ratio, "1", kPositive,
                       "Damping ratio of that spool lag (typical 0.7)."),
      HYDROSTEER_FIELD(actuator_latency_s, "s", {0.0, 0.1},
                       "Delay D_a from the command's instant to the valve (computation, D/A "
                       "write): the law predicts to t_k + D_a and aims at the reference there; "
                       "latency_periods is the sensor side."),
      HYDROSTEER_FIELD(lag_adaptation_rate_per_s, "1/s", kNonNegative,
                       "Adaptation rate gamma_lag of the extra model lag delta (the model "
                       "velocity is theta b (x_v - delta x_v')); 0 keeps delta = 0."),
      HYDROSTEER_FIELD(lag_adaptation_acceleration_m_per_s2, "m/s^2", kPositive,
                       "Normalisation a_0 of the lag adaptation: delta' = -gamma_lag a d^ / "
                       "(a_0^2 + a^2)."),
      HYDROSTEER_FIELD(min_extra_lag_s, "s", {-0.1, 0.0},
                       "Lower end delta_min of the projection box of the extra lag (<= 0: less "
                       "lag than the model's spool and latency)."),
      HYDROSTEER_FIELD(max_extra_lag_s, "s", {0.0, 0.1},
                       "Upper end delta_max of the projection box of the extra lag (>= 0)."),
      HYDROSTEER_FIELD(compliance_gain, "1", {0.0, 10.0},
                       "kappa: the observer runs on z = y + kappa c_p p_L (the oil column's "
                       "compliance from the measured load pressure); 0: on y alone (the default; "
                       "1 on the realistic rig and over U)."),
      HYDROSTEER_FIELD(pressure_rate_bandwidth_rad_per_s, "rad/s", kNonNegative,
                       "Bandwidth of the filtered load-pressure rate fed forward; 0: none."),
      HYDROSTEER_FIELD(measured_pressure_weight, "1", {0.0, 1.0},
                       "w: the flow gain at w p_L (measured) + (1 - w) p_Ld (desired)."),
      HYDROSTEER_FIELD(pressure_offset_bandwidth_rad_per_s, "rad/s", kNonNegative,
                       "Bandwidth of the estimate of the load-pressure offset (the slow part of "
                       "measured - desired load pressure), removed before the flow gain and the "
                       "compliance use the measured pressure; 0: none."),
      HYDROSTEER_FIELD(supply_estimate_bandwidth_rad_per_s, "rad/s", kNonNegative,
                       "Bandwidth of the supply-pressure estimate p1 + p2 - 2 p_r from the "
                       "measured chamber pressures, used in the flow gain; 0: the design plant's "
                       "supply pressure."),
      HYDROSTEER_FIELD(friction_adaptation_bandwidth_rad_per_s, "rad/s", kNonNegative,
                       "Bandwidth of the Coulomb friction estimate F^ in the desired load pressure "
                       "p_Ld + F^ tanh(r' / v_f) / A, fitted to the measured load pressure; 0: no "
                       "friction model."),
      HYDROSTEER_FIELD(friction_smoothing_velocity_m_per_s, "m/s", kPositive,
                       "Smoothing velocity v_f of that friction model's sign."),
      HYDROSTEER_FIELD(anticipated_pressure_rate_weight, "1", {0.0, 1.0},
                       "w_d: the compliance feedforward adds w_d (p_Ld'(t + lead + lag) - "
                       "p_Ld'(t)), the desired load pressure's rate where the command acts; 0: "
                       "the measured rate only."),
      HYDROSTEER_FIELD(acquisition_gain_ratio, "1", {1.0, 100.0},
                       "a: the loop starts with a times k_p, omega_o and both adaptation rates "
                       "and narrows to the gains themselves over acquisition_time_s (quintic "
                       "smoothstep); 1: no acquisition phase."),
      HYDROSTEER_FIELD(acquisition_time_s, "s", kPositive,
                       "tau_a: duration of the acquisition phase's narrowing."),
      HYDROSTEER_FIELD(latency_periods, "1", 0, S::kMaxLatencyPeriods,
                       "Age L of the position sample in control periods (the loop's I/O latency); "
                       "the observer corrects at the sample's instant and predicts through the "
                       "L commands sent since."),
  };
};

}  // namespace hydrosteer
