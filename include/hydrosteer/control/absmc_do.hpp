#pragma once
/// \file
/// ABSMC-DO: adaptive backstepping sliding-mode control with a disturbance observer, the
/// paper's controller (Section 3), as corrected in docs/controllers.md:
///   e1, e2, e3 and a1, a2 from eqs. (10), (11), (16)      (backstepping_errors.hpp)
///   s  = c1 e1 + c2 e2 + e3                                 (18)
///   s' = -eps sgn(s) - k3 s                                 (19), reaching law
///   u  = (-eps sgn(s) - k3 s - c1 e1' - c2 e2' - f0 + a2' - z2) / g0     (21)/(29) corrected
///   ESO (22)-(24) with the corrected second equation        (extended_state_observer.hpp)
/// f0 = theta1 x1 + theta2 x2 + theta3 x3 and g0 = g(x, sgn u) of the nominal design model.
///
/// The algebraic loop g0(sgn u): g0 > 0, so sgn(u) = sgn(numerator) and g0 is evaluated with
/// the sign of the numerator and the measured load pressure p1 - p2 -- no iteration needed.
/// The radicand p_s - sgn(u) p_L is floored at `min_radicand_fraction * p_s` so a pressure
/// reading near p_s cannot make g0 vanish (it would ask for an infinite voltage).
///
/// Gain replacement (`set_gains`) is applied between updates. It is not bumpless in general:
/// the law has no integrator to re-initialise, so u jumps by the change of the static terms
/// (k3 s, eps sgn s, ...); the observer states are kept, so z2 does not restart.

#include <array>
#include <cstdint>
#include <string_view>
#include <tuple>

#include "hydrosteer/control/backstepping_core.hpp"
#include "hydrosteer/control/extended_state_observer.hpp"
#include "hydrosteer/control/state_estimator.hpp"
#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::control {

enum class SignFunction : std::uint8_t { kExact = 0, kBoundaryLayer = 1 };

/// The shared gains (backstepping_core.hpp) with k1 = 200, k2 = 320, and ABSMC-DO's own.
struct AbsmcDoGains : BacksteppingGains {
  static constexpr std::string_view kTypeName = "absmc-do";
  AbsmcDoGains() noexcept : BacksteppingGains{.k1_per_s = 200.0, .k2_per_s = 320.0} {}
  double k3_per_s = 40.0;
  double switching_gain_m_per_s3 = 0.5;  ///< eps
  double c1_per_s2 = 1.0;
  double c2_per_s = 2.0;
  double beta1_per_s = 4000.0;
  double beta2 = 8000.0;                 ///< (m/s^3)/(m/s^2)^a
  double fal_exponent = 0.05;            ///< a
  double fal_linear_width_m_per_s2 = 0.1;  ///< delta
  double boundary_layer_width_m_per_s2 = 1.0;
  int observer_substeps = 1;
  SignFunction sign_function = SignFunction::kExact;

  [[nodiscard]] ObserverGains observer() const noexcept {
    return {beta1_per_s, beta2, fal_exponent, fal_linear_width_m_per_s2};
  }
};

class AbsmcDo {
 public:
  static constexpr std::array<std::string_view, 11> kSignalNames{
      "e1_m", "e2_m_per_s", "e3_m_per_s2", "s_m_per_s2", "z1_m_per_s2", "z2_m_per_s3",
      "velocity_estimate_m_per_s", "acceleration_estimate_m_per_s2", "input_gain_m_per_s3_V",
      "unsaturated_V", "switching_m_per_s3"};

  /// Validates the gains and builds the nominal design model; throws std::invalid_argument.
  AbsmcDo(const AbsmcDoGains& gains, const model::PlantParameters& nominal,
          double control_period_s, const MeasurementRange& range = {});

  void reset() noexcept;
  [[nodiscard]] Command update(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] std::array<double, 11> signals() const noexcept { return signals_; }

  /// Replaces the gains between updates (false, old gains kept, if out of bounds or if the
  /// sub-step count changes, which would change the observer's discretisation).
  bool set_gains(const AbsmcDoGains& gains) noexcept;
  [[nodiscard]] const AbsmcDoGains& gains() const noexcept { return gains_; }
  [[nodiscard]] double control_period_s() const noexcept { return core_.period_s(); }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return core_.dropped_samples(); }
  [[nodiscard]] const model::DesignModel& design_model() const noexcept {
    return core_.design_model();
  }

  /// The controller's memory (controller_state.hpp): the state estimator's kinematic observer
  /// {p (m), v (m/s), b (m/s^2)} and differentiator {z0 (m), z1 (m/s)}, then the ESO's
  /// {z1 (m/s^2), z2 (m/s^3)} (eqs. 22-24).
  static constexpr std::size_t kStateSize =
      StateEstimator::kStateSize + 2 + MeasurementPredictor::kStateSize;
  [[nodiscard]] std::array<double, kStateSize> state() const noexcept;
  void set_state(const std::array<double, kStateSize>& x) noexcept;
  /// Holds eps sgn(s) (eq. 19) at its value of the last update (controller_state.hpp); true
  /// when there is such a jump to hold (exact sign and eps > 0).
  bool hold_switching(bool hold) noexcept;

 private:
  /// The law itself, on the predicted measurement and the previewed reference.
  [[nodiscard]] Command update_law(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] double switching(double s) const noexcept;
  [[nodiscard]] double input_gain(double sign_u, double load_pressure_Pa) const noexcept;
  void restart() noexcept;  ///< reset() keeping the dropped-sample count

  AbsmcDoGains gains_;
  BacksteppingCore core_;
  ExtendedStateObserver observer_;
  bool switching_held_ = false;
  double last_switching_m_per_s3_ = 0.0;  ///< eps sgn(s) of the last update
  double last_known_rate_ = 0.0;  ///< phi of the last good update, m/s^3 (dropped samples)
  std::array<double, 11> signals_{};
};

}  // namespace hydrosteer::control

namespace hydrosteer {

template <>
struct Describe<control::AbsmcDoGains> {
  using S = control::AbsmcDoGains;
  using Shared = BacksteppingRows<S>;  // k1, k2, the estimator's and the limit's rows
  static constexpr auto fields = std::tuple_cat(
      Shared::feedback,
      std::tuple{
          HYDROSTEER_FIELD(k3_per_s, "1/s", kPositive,
                           "Exponential reaching gain k3 of s' = -eps sgn(s) - k3 s (eq. 19)."),
          HYDROSTEER_FIELD(switching_gain_m_per_s3, "m/s^3", kNonNegative,
                           "Switching gain eps of the reaching law (eq. 19); must exceed |D - "
                           "z2|."),
          HYDROSTEER_FIELD(c1_per_s2, "1/s^2", kPositive,
                           "Sliding surface s = c1 e1 + c2 e2 + e3 (eq. 18); xi^2 + c2 xi + c1 "
                           "Hurwitz."),
          HYDROSTEER_FIELD(c2_per_s, "1/s", kPositive, "Sliding surface coefficient c2."),
          HYDROSTEER_FIELD(beta1_per_s, "1/s", kPositive, "ESO gain beta1 (eq. 23)."),
          HYDROSTEER_FIELD(beta2, "(m/s^3)/(m/s^2)^a", kPositive,
                           "ESO gain beta2 of fal() (eq. 23, corrected: the paper prints beta1)."),
          HYDROSTEER_FIELD(fal_exponent, "1", {0.0, 1.0, true, true},
                           "Exponent a of fal (eq. 24), 0 < a < 1."),
          HYDROSTEER_FIELD(fal_linear_width_m_per_s2, "m/s^2", kPositive,
                           "Linear zone delta of fal (eq. 24)."),
          HYDROSTEER_FIELD(boundary_layer_width_m_per_s2, "m/s^2", kPositive,
                           "Width of the boundary layer when sign_function = 'boundary_layer'."),
      },
      Shared::estimation, PredictorRows<S>::model,
      std::tuple{
          HYDROSTEER_FIELD(observer_substeps, "1", 1, 64,
                           "Semi-implicit ESO sub-steps per control period (1 is stable for the "
                           "paper's gains)."),
      },
      PredictorRows<S>::sample_age,
      std::tuple{
          HYDROSTEER_FIELD(sign_function, {"exact", "boundary_layer"},
                           "sgn(s) in the reaching law: 'exact' (paper) or 'boundary_layer' "
                           "(saturation with boundary_layer_width_m_per_s2)."),
      },
      Shared::acquisition);
};
}  // namespace hydrosteer
