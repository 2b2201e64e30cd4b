#pragma once
/// \file
/// ABC: classical adaptive backstepping on the third-order model (paper eq. 8), the paper's
/// second baseline. The paper gives only its gains (k1 = 100, k2 = 30, k3 = 50); the
/// adaptation law below is hydrosteer's design (docs/controllers.md, "ABC").
///
/// Model with unknown parameters, x = [x1, x2, x3]:
///   x3' = theta1 x1 + theta2 x2 + theta3 x3 + d + b w,   w = g_n(x, sgn u) u
/// theta1 (load stiffness term) is kept at its nominal value; theta2, theta3, the lumped
/// disturbance d and the input-gain multiplier b (b = 1 nominal) are estimated (theta3's
/// adaptation gain defaults to 0: its regressor x3 shares the pressure noise with e3).
/// Steps 1-2 as ABSMC-DO (backstepping_errors.hpp); step 3 with
///   V3 = V2 + e3^2/2 + sum theta~_i^2/(2 gamma_i) + b~^2/(2 gamma_b):
///   b^ w = -k3 e3 - e2 + a2' - theta1 x1 - theta2^ x2 - theta3^ x3 - d^
///   theta2^' = Proj(gamma2 e3 x2),  theta3^' = Proj(gamma3 e3 x3),  d^' = Proj(gamma_d e3),
///   b^' = Proj(gamma_b e3 w)
/// gives V3' = -k1 e1^2 - k2 e2^2 - k3 e3^2 (+ a non-positive projection term).
/// Robust adaptation (Ioannou & Sun ch. 8): each law also gets the sigma-modification
/// -sigma (estimate - nominal) (default sigma = 10/s), optionally a dead zone on e3, and the
/// regressors may be the reference's instead of the estimated state's (docs/controllers.md,
/// "ABC": e3 and x2, x3, w share the sensor noise, which without the leakage made the estimates
/// drift for the whole run).
/// Projection boxes: theta2, theta3 in [r theta_n, theta_n / r] (both negative, r = the bound
/// ratio), |d| <= d_max, b in [b_min, b_max] with b_min > 0 so the law is never singular.
/// The estimates are integrated by explicit Euler at the control period and clamped (the
/// discrete projection); sgn(u) = sgn(b^ w) as for ABSMC-DO.
///
/// Gain replacement (`set_gains`) keeps the estimates; the output jumps by the change of the
/// static feedback terms (no integrator to re-initialise).

#include <array>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <vector>

#include "hydrosteer/control/backstepping_core.hpp"
#include "hydrosteer/control/projection.hpp"
#include "hydrosteer/control/state_estimator.hpp"
#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::control {

/// What the adaptation laws multiply e3 by (docs/controllers.md, "ABC").
enum class AdaptationRegressor : std::uint8_t {
  kState = 0,      ///< the estimated x2, x3 and the applied w (the classical law, default)
  kReference = 1,  ///< desired-trajectory regressors yd', yd'', w_d: no measurement noise
};

/// The shared gains (backstepping_core.hpp) with the paper's k1 = 100, k2 = 30, and ABC's own.
struct AbcGains : BacksteppingGains {
  static constexpr std::string_view kTypeName = "abc";
  AbcGains() noexcept : BacksteppingGains{.k1_per_s = 100.0, .k2_per_s = 30.0} {}
  double k3_per_s = 50.0;
  double theta2_adaptation_per_m2 = 1.0e6;        ///< gamma2, 1/m^2
  double theta3_adaptation_s2_per_m2 = 0.0;       ///< gamma3, s^2/m^2 (0: theta3 nominal)
  double disturbance_adaptation_per_s2 = 20.0;    ///< gamma_d, 1/s^2
  double input_gain_adaptation_s4_per_m2 = 2.0e-6;  ///< gamma_b, s^4/m^2
  double parameter_bound_ratio = 3.0;             ///< r >= 1: theta in [r theta_n, theta_n/r]
  double max_abs_disturbance_m_per_s3 = 5000.0;   ///< d_max
  double min_input_gain_ratio = 0.5;              ///< b_min
  double max_input_gain_ratio = 2.0;              ///< b_max
  // Robust adaptation (docs/controllers.md, "Robust adaptation"): sigma = 10/s, a memory of
  // 0.1 s, settled every estimate in the measured sweep and lowered the RMSE; a dead zone
  // (delta > 0) also stops the drift but costs tracking where the noise is low, so it is off.
  double adaptation_leakage_per_s = 10.0;      ///< sigma of the sigma-modification, 1/s
  double adaptation_dead_zone_m_per_s2 = 0.0;  ///< delta: no adaptation while |e3| <= delta, m/s^2
  AdaptationRegressor adaptation_regressor = AdaptationRegressor::kState;
};

/// Every rule the gains must satisfy (the table's bounds; the input-gain ratio box ordered and
/// containing the nominal 1); empty: valid. The constructor and the loader both read these.
[[nodiscard]] std::vector<FieldError> validate(const AbcGains& gains);

class Abc {
 public:
  static constexpr std::array<std::string_view, 11> kSignalNames{
      "e1_m", "e2_m_per_s", "e3_m_per_s2", "theta2_estimate_per_s2", "theta3_estimate_per_s",
      "disturbance_estimate_m_per_s3", "input_gain_ratio_estimate", "velocity_estimate_m_per_s",
      "acceleration_estimate_m_per_s2", "input_gain_m_per_s3_V", "unsaturated_V"};

  Abc(const AbcGains& gains, const model::PlantParameters& nominal, double control_period_s,
      const MeasurementRange& range = {});

  void reset() noexcept;
  [[nodiscard]] Command update(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] std::array<double, 11> signals() const noexcept { return signals_; }

  /// Replaces gains between updates (false if out of bounds or if a structural setting --
  /// state acquisition, Lipschitz constant, projection boxes -- changes).
  bool set_gains(const AbcGains& gains) noexcept;
  [[nodiscard]] const AbcGains& gains() const noexcept { return gains_; }
  [[nodiscard]] double control_period_s() const noexcept { return core_.period_s(); }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return core_.dropped_samples(); }

  struct Estimates {
    double theta2_per_s2;
    double theta3_per_s;
    double disturbance_m_per_s3;
    double input_gain_ratio;
  };
  [[nodiscard]] Estimates estimates() const noexcept { return estimates_; }

  /// The controller's memory (controller_state.hpp): the state estimator's, then theta2^
  /// (1/s^2), theta3^ (1/s), d^ (m/s^3) and b^ (1).
  static constexpr std::size_t kStateSize =
      StateEstimator::kStateSize + 4 + MeasurementPredictor::kStateSize;
  [[nodiscard]] std::array<double, kStateSize> state() const noexcept;
  void set_state(const std::array<double, kStateSize>& x) noexcept;
  [[nodiscard]] const model::DesignModel& design_model() const noexcept {
    return core_.design_model();
  }
  [[nodiscard]] ProjectionBox theta2_box() const noexcept { return theta2_box_; }
  [[nodiscard]] ProjectionBox theta3_box() const noexcept { return theta3_box_; }
  [[nodiscard]] ProjectionBox disturbance_box() const noexcept { return disturbance_box_; }
  [[nodiscard]] ProjectionBox input_gain_box() const noexcept { return input_gain_box_; }

 private:
  /// The law itself, on the predicted measurement and the previewed reference.
  [[nodiscard]] Command update_law(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] double nominal_gain(double sign_u, double load_pressure_Pa) const noexcept;
  [[nodiscard]] Estimates nominal_estimates() const noexcept;
  void restart() noexcept;  ///< reset() keeping the dropped-sample count

  AbcGains gains_;
  BacksteppingCore core_;
  ProjectionBox theta2_box_, theta3_box_, disturbance_box_, input_gain_box_;
  Estimates estimates_{};
  std::array<double, 11> signals_{};
};

}  // namespace hydrosteer::control

namespace hydrosteer {

template <>
struct Describe<control::AbcGains> {
  using S = control::AbcGains;
  using Shared = BacksteppingRows<S>;  // k1, k2, the estimator's and the limit's rows
  static constexpr auto fields = std::tuple_cat(
      Shared::feedback,
      std::tuple{
          HYDROSTEER_FIELD(k3_per_s, "1/s", kPositive, "Backstepping gain k3 (paper: 50)."),
          HYDROSTEER_FIELD(theta2_adaptation_per_m2, "1/m^2", kNonNegative,
                           "gamma2 of theta2^' = gamma2 e3 x2 (0 freezes the estimate)."),
          HYDROSTEER_FIELD(theta3_adaptation_s2_per_m2, "s^2/m^2", kNonNegative,
                           "gamma3 of theta3^' = gamma3 e3 x3. Default 0 (theta3 kept nominal): "
                           "x3 and e3 share the pressure noise, so e3 x3 has a positive mean "
                           "that drives theta3^ to its bound."),
          HYDROSTEER_FIELD(disturbance_adaptation_per_s2, "1/s^2", kNonNegative,
                           "gamma_d of d^' = gamma_d e3."),
          HYDROSTEER_FIELD(input_gain_adaptation_s4_per_m2, "s^4/m^2", kNonNegative,
                           "gamma_b of b^' = gamma_b e3 g_n u."),
          HYDROSTEER_FIELD(parameter_bound_ratio, "1", {1.0, 1.0e3},
                           "theta2^, theta3^ stay in [r theta_n, theta_n / r] (theta_n < 0, "
                           "nominal)."),
          HYDROSTEER_FIELD(max_abs_disturbance_m_per_s3, "m/s^3", kNonNegative, "|d^| <= d_max."),
          HYDROSTEER_FIELD(min_input_gain_ratio, "1", kPositive,
                           "Lower bound b_min > 0 of the input-gain multiplier estimate "
                           "(non-singular law)."),
          HYDROSTEER_FIELD(max_input_gain_ratio, "1", kPositive,
                           "Upper bound b_max of the input-gain multiplier estimate (>= b_min)."),
      },
      Shared::estimation,
      std::tuple{
          HYDROSTEER_FIELD(adaptation_leakage_per_s, "1/s", {0.0, 1.0e3},
                           "sigma of the sigma-modification: every law gets -sigma (estimate - "
                           "nominal), so the noise-driven bias of e3 times its regressor makes a "
                           "bounded offset instead of a drift (0: the classical law; estimates "
                           "then forget within about 3/sigma s)."),
          HYDROSTEER_FIELD(adaptation_dead_zone_m_per_s2, "m/s^2", kNonNegative,
                           "Dead zone delta of the adaptation: the laws integrate e3 - sat(e3, "
                           "delta), so an e3 within the noise band |e3| <= delta adapts nothing "
                           "(0: the classical law)."),
      },
      PredictorRows<S>::rows, Shared::acquisition,
      std::tuple{
          HYDROSTEER_FIELD(adaptation_regressor, {"state", "reference"},
                           "Regressors of the adaptation: 'state' (default: the estimated x2, x3 "
                           "and the applied input w) or 'reference' (the reference's yd', yd'' "
                           "and the nominal input w_d it needs, so measurement noise does not "
                           "enter them; under an external force the estimates run to their box "
                           "faces, docs/controllers.md)."),
      });
};
}  // namespace hydrosteer
