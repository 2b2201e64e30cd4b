#pragma once
/// \file
/// PID position controller, the paper's baseline (Section 4.1), in parallel form:
///   u = K_p e + I + D + F,   e = r - y,   F = K_v r' + K_a r''  (reference feedforward)
///   I' = K_i e (+ anti-windup term),   T_f D' + D = -K_d y'   (derivative on measurement)
/// F is the industrial servo-drive feedforward: velocity feedforward K_v r' supplies the flow the
/// reference velocity needs (ideal K_v = 1 / the valve's velocity gain, V s/m), acceleration
/// feedforward K_a r'' the pressure to accelerate the load. Both default to 0 (plain PID).
/// Derivative on the measurement avoids the derivative kick of reference steps; the
/// first-order filter (time constant T_f) limits the gain on sensor noise to K_d / T_f.
/// Discretisation at the control period T: the filter by backward Euler (stable for any T_f,
/// T_f = 0 gives the plain backward difference), the integrator by forward Euler after the
/// output is formed (the output at t_k uses I_k, no algebraic loop).
///
/// Anti-windup (explicit choice, Astrom & Hagglund, Advanced PID Control, sec. 3.5):
///   none                 I' = K_i e
///   conditional          integrate only unless the output is saturated and e pushes further
///                        into saturation (conditional integration / clamping)
///   back_calculation     I' = K_i e + (u_sat - u_raw) / T_t, tracking time constant T_t
///
/// Bumpless gain change (`set_gains`): the integrator is stored in volts and re-initialised so
/// that the new gains reproduce the last applied output at the last sample. `preset_output`
/// gives a bumpless start (manual-to-automatic transfer) from a known valve command.
///
/// Units: the paper prints kp = 0.0005, ki = 0.04, kd = 1.5 without units; docs/controllers.md
/// discusses their possible meaning. hydrosteer's gains are SI: V/m, V/(m s), V s/m.

#include <array>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <vector>

#include "hydrosteer/control/measurement_predictor.hpp"
#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {

enum class AntiWindup : std::uint8_t { kNone = 0, kConditional = 1, kBackCalculation = 2 };

struct PidGains {
  static constexpr std::string_view kTypeName = "pid";
  double proportional_V_per_m = 1500.0;          ///< K_p, V/m
  double integral_V_per_m_s = 5.0e4;             ///< K_i, V/(m s)
  double derivative_V_s_per_m = 0.0;             ///< K_d, V s/m
  double derivative_filter_time_constant_s = 2.0e-3;  ///< T_f, s
  double tracking_time_constant_s = 0.02;        ///< T_t of back-calculation, s
  double output_limit_V = 10.0;                  ///< |u| <= limit, V
  AntiWindup anti_windup = AntiWindup::kBackCalculation;
  double velocity_feedforward_V_s_per_m = 0.0;       ///< K_v on r', V s/m (0: none)
  double acceleration_feedforward_V_s2_per_m = 0.0;  ///< K_a on r'', V s^2/m (0: none)
  // The shared measurement predictor (measurement_predictor.hpp); off by default.
  int predictor_sample_age_periods = 0;              ///< L, periods
  double predictor_latency_s = 0.0;                  ///< D_a, s
  double predictor_spool_bandwidth_rad_per_s = 0.0;  ///< 0: static valve model
};

/// Every rule the gains must satisfy at control period T_c (the table's bounds, and the
/// back-calculation time constant T_t >= T_c); empty: valid. The constructor and the loader
/// both read these.
[[nodiscard]] std::vector<FieldError> validate(const PidGains& gains, double control_period_s);

class Pid {
 public:
  static constexpr std::array<std::string_view, 6> kSignalNames{
      "error_m", "proportional_V", "integral_V", "derivative_V", "filtered_velocity_m_per_s",
      "unsaturated_V"};

  /// Validates the gains (std::invalid_argument naming the field and its valid range). The
  /// nominal plant is the measurement predictor's model (its velocity gain); without one
  /// (the first form) the predictor must be off.
  Pid(const PidGains& gains, double control_period_s, const MeasurementRange& range = {});
  Pid(const PidGains& gains, const model::PlantParameters& nominal, double control_period_s,
      const MeasurementRange& range = {});

  void reset() noexcept;
  [[nodiscard]] Command update(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] std::array<double, 6> signals() const noexcept {
    return {error_m_, proportional_V_, integral_V_, derivative_V_, filtered_velocity_m_per_s_,
            unsaturated_V_};
  }

  /// Replaces the gains between two updates without a bump in the output. Returns false (and
  /// keeps the old gains) if `gains` is outside its table's bounds. noexcept, allocation-free.
  bool set_gains(const PidGains& gains) noexcept;
  /// The next update starts from `output_V` (the integrator absorbs the difference).
  void preset_output(double output_V) noexcept;
  [[nodiscard]] const PidGains& gains() const noexcept { return gains_; }
  [[nodiscard]] double control_period_s() const noexcept { return period_s_; }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return dropped_samples_; }

  /// The controller's memory (controller_state.hpp): {previous position y_k-1 (m), filtered
  /// velocity v_f (m/s), integral I (V)}, then the measurement predictor's.
  static constexpr std::size_t kStateSize = 3 + MeasurementPredictor::kStateSize;
  [[nodiscard]] std::array<double, kStateSize> state() const noexcept;
  void set_state(const std::array<double, kStateSize>& x) noexcept;

 private:
  /// The law itself, on the predicted measurement and the previewed reference.
  [[nodiscard]] Command update_law(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] double feedforward(double reference_velocity_m_per_s,
                                   double reference_acceleration_m_per_s2) const noexcept {
    return gains_.velocity_feedforward_V_s_per_m * reference_velocity_m_per_s +
           gains_.acceleration_feedforward_V_s2_per_m * reference_acceleration_m_per_s2;
  }
  PidGains gains_;
  double period_s_;
  MeasurementRange range_;
  MeasurementPredictor predictor_;
  // state
  bool primed_ = false;
  bool preset_pending_ = false;
  double preset_V_ = 0.0;
  double previous_position_m_ = 0.0;
  double last_reference_velocity_m_per_s_ = 0.0;
  double last_reference_acceleration_m_per_s2_ = 0.0;
  double filtered_velocity_m_per_s_ = 0.0;
  double integral_V_ = 0.0;
  double last_output_V_ = 0.0;
  Command last_command_{};  ///< held on a dropped sample
  std::int64_t dropped_samples_ = 0;
  // signals
  double error_m_ = 0.0;
  double proportional_V_ = 0.0;
  double derivative_V_ = 0.0;
  double unsaturated_V_ = 0.0;
};

}  // namespace hydrosteer::control

namespace hydrosteer {

template <>
struct Describe<control::PidGains> {
  using S = control::PidGains;
  static constexpr auto fields = std::tuple_cat(
      std::tuple{
          HYDROSTEER_FIELD(proportional_V_per_m, "V/m", kNonNegative, "Proportional gain K_p."),
          HYDROSTEER_FIELD(integral_V_per_m_s, "V/(m*s)", kNonNegative,
                           "Integral gain K_i (K_p / T_i)."),
          HYDROSTEER_FIELD(derivative_V_s_per_m, "V*s/m", kNonNegative,
                           "Derivative gain K_d (K_p T_d), acting on the measured position."),
          HYDROSTEER_FIELD(derivative_filter_time_constant_s, "s", kNonNegative,
                           "Time constant T_f of the first-order derivative filter (0: "
                           "unfiltered)."),
          HYDROSTEER_FIELD(tracking_time_constant_s, "s", kPositive,
                           "Tracking time constant T_t of back-calculation anti-windup."),
          HYDROSTEER_FIELD(output_limit_V, "V", kPositive, "Command limit |u| <= output_limit_V."),
          HYDROSTEER_FIELD(velocity_feedforward_V_s_per_m, "V*s/m", kNonNegative,
                           "Velocity feedforward K_v: adds K_v r' to the command (0: none; ideal: "
                           "1 / the valve's velocity gain)."),
          HYDROSTEER_FIELD(acceleration_feedforward_V_s2_per_m, "V*s^2/m", kNonNegative,
                           "Acceleration feedforward K_a: adds K_a r'' to the command (0: none)."),
      },
      PredictorRows<S>::rows,
      std::tuple{
          HYDROSTEER_FIELD(anti_windup, {"none", "conditional", "back_calculation"},
                           "Anti-windup: 'none', 'conditional' (conditional integration / "
                           "clamping) or 'back_calculation' (tracking with "
                           "tracking_time_constant_s)."),
      });
};

}  // namespace hydrosteer
