#pragma once
/// \file
/// The path from a valve command to the piston's velocity as a design model sees it, shared by
/// every law that predicts through the loop's latency (ARC-LESO's observer and Smith
/// prediction; the measurement predictor the other laws can switch on,
/// measurement_predictor.hpp). docs/controllers.md, "ARC-LESO", derives it.
///
///   y' = b(r) x_v,   x_v'' = w_v^2 (u_v - x_v) - 2 zeta_v w_v x_v'   (x_v in volts; w_v = 0: x_v = u_v)
///
/// with the flow-source velocity gain b = K_v sqrt(p_s - sgn p_Ld) / A taken at the desired
/// load pressure p_Ld = (m r'' + B r' + k_s r) / A (no pressure sensor enters), and the valve
/// voltage u_v the commands delayed by the I/O latency:
///   - the sample that arrives at t_k is L periods old (sample_age_periods: the sensor side);
///   - the command computed at t_k reaches the valve at t_k + D_a (actuator_latency_s, the
///     computation and D/A side), D_a = (m + phi) T: period [t_j, t_j+1) holds u_{j-m-1} on its
///     head [t_j, t_j + phi T) and u_{j-m} on the rest.
/// Seen from the sample's instant t_k - L T, the command u_k acts from t_k + D_a: the model
/// predicts across that horizon, L + m whole periods and a head of phi T, from the commands
/// already sent (a fixed history, newest first). Each segment is the exact zero-order-hold
/// discretisation of the spool (the exponential of the augmented matrix, computed once).

#include <array>
#include <string_view>

#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {

/// The desired-trajectory velocity gain of the flow source.
class FlowSource {
 public:
  /// Throws std::invalid_argument when the nominal plant has no positive velocity gain.
  FlowSource(const model::PlantParameters& nominal, double min_radicand_fraction);
  /// b(sgn, r) = K_v sqrt(max(p_s - sgn p_Ld, floor)) / A, m/(s V).
  [[nodiscard]] double velocity_gain(double sign_u, const ReferenceSample& r) const noexcept;
  /// b at zero load pressure.
  [[nodiscard]] double nominal_gain() const noexcept;
  /// b(sgn, p_L) at a given load pressure.
  [[nodiscard]] double velocity_gain_at(double sign_u, double load_pressure_Pa) const noexcept;
  /// b(sgn, p_L) with the supply-to-return pressure difference p_s - p_r given (an estimate)
  /// instead of the design plant's.
  [[nodiscard]] double velocity_gain_at(double sign_u, double load_pressure_Pa,
                                        double supply_pressure_Pa) const noexcept;
  /// The design plant's p_s - p_r, Pa.
  [[nodiscard]] double supply_pressure() const noexcept { return supply_pressure_Pa_; }
  /// The design plant's return pressure p_r, Pa.
  [[nodiscard]] double return_pressure() const noexcept { return return_pressure_Pa_; }
  /// The desired load pressure p_Ld(r) = (m r'' + B r' + k_s r) / A.
  [[nodiscard]] double desired_load_pressure(const ReferenceSample& r) const noexcept;
  /// Its rate, (m r''' + B r'' + k_s r') / A, Pa/s.
  [[nodiscard]] double desired_load_pressure_rate(const ReferenceSample& r) const noexcept;
  /// The load pressure that holds the load at rest at `position_m`, k_s y / A.
  [[nodiscard]] double rest_load_pressure(double position_m) const noexcept;
  [[nodiscard]] double piston_area() const noexcept { return area_m2_; }

 private:
  double flow_gain_per_area_ = 0.0;  ///< K_v / A, m/(s V sqrt(Pa))
  double supply_pressure_Pa_ = 0.0;  ///< p_s - p_r
  double return_pressure_Pa_ = 0.0;
  double mass_kg_ = 0.0;
  double damping_N_s_per_m_ = 0.0;
  double stiffness_N_per_m_ = 0.0;
  double area_m2_ = 0.0;
  double min_radicand_fraction_ = 0.0;
};

struct CommandPathSettings {
  double spool_bandwidth_rad_per_s = 150.0;  ///< w_v; 0: a static valve
  double spool_damping_ratio = 0.7;          ///< zeta_v
  int sample_age_periods = 0;                ///< L
  double actuator_latency_s = 0.0;           ///< D_a
};

class CommandPath {
 public:
  /// Commands kept: L + m + 1 of them at most (L + m <= kMaxHistory - 1).
  static constexpr int kMaxHistory = 8;

  /// Throws std::invalid_argument for a negative or non-finite latency, or one beyond the
  /// history.
  CommandPath(const CommandPathSettings& settings, double control_period_s);

  struct Spool {
    double position_V = 0.0;
    double rate_V_per_s = 0.0;
  };
  /// What the model spool does over a stretch of time: where it ends, the integral of its
  /// position (V s) and its change (V).
  struct Motion {
    Spool end;
    double integral_V_s = 0.0;
    double change_V = 0.0;  ///< of the spool's position
  };

  /// One control period whose valve voltage is `before_V` over the head (phi T) and `after_V`
  /// over the rest (the whole period when phi = 0).
  [[nodiscard]] Motion period(const Spool& x, double before_V, double after_V) const noexcept;
  /// The head alone (phi T with `u_V`); nothing happens when phi = 0.
  [[nodiscard]] Motion head(const Spool& x, double u_V) const noexcept;

  /// Whole periods from the sample's instant to t_k + m T: L + m.
  [[nodiscard]] int whole_periods() const noexcept { return whole_; }
  /// phi T, s (0: none).
  [[nodiscard]] double head_s() const noexcept { return head_s_; }
  /// D_a: from t_k to the instant the command of t_k reaches the valve, s.
  [[nodiscard]] double preview_s() const noexcept { return settings_.actuator_latency_s; }
  [[nodiscard]] const CommandPathSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] double control_period_s() const noexcept { return period_s_; }

  /// The valve voltages of period p of the horizon (p = 0: the period from the sample's
  /// instant), given the history and the command of t_k, `now_V` (which period L + m - 1 = -1
  /// would need: a loop without latency).
  [[nodiscard]] double after_voltage(int p, double now_V) const noexcept {
    const int i = whole_ - p - 1;
    return i < 0 ? now_V : history_[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] double before_voltage(int p, double now_V) const noexcept {
    const int i = whole_ - p;
    return i < 0 ? now_V : history_[static_cast<std::size_t>(i)];
  }

  /// Enters u_k once the period's work is done (the history shifts).
  void push(double u_V) noexcept;
  void reset() noexcept;
  /// The commands, newest first (u_{k-1}, u_{k-2}, ...), for the sampled-loop state.
  [[nodiscard]] const std::array<double, kMaxHistory>& history() const noexcept { return history_; }
  void set_history(const std::array<double, kMaxHistory>& h) noexcept { history_ = h; }

 private:
  /// The exact discretisation of the spool over one segment of `duration`.
  struct Segment {
    std::array<double, 4> phi{};  ///< row-major 2x2
    std::array<double, 2> gamma{};
    std::array<double, 2> integral{};
    double integral_u = 0.0;
    double duration_s = 0.0;
  };
  [[nodiscard]] Segment discretise(double duration_s) const;
  [[nodiscard]] Motion advance(const Segment& s, const Spool& x, double u) const noexcept;

  CommandPathSettings settings_;
  double period_s_;
  int whole_ = 0;
  double head_s_ = 0.0;
  Segment full_, head_, tail_;
  std::array<double, kMaxHistory> history_{};
};

/// The reference `lead_s` ahead, by its Taylor series to the jerk (the jerk itself held).
[[nodiscard]] ReferenceSample preview(const ReferenceSample& r, double lead_s) noexcept;

}  // namespace hydrosteer::control
