#pragma once
/// \file
/// State acquisition for the model-based controllers: x = [position, velocity, acceleration]
/// from what the rig measures (position and two chamber pressures), or from the simulation's
/// truth fields for studies. Selected per controller in its config.
///
///  - ideal:          x2, x3 from Measurement::true_* (simulation only; NaN on the rig, which
///                    the controller then reports as a non-finite measurement).
///  - differentiator: x2 from a robust exact differentiator on the position alone; x3 from the
///                    force balance of the nominal model, a = (A p_L - B x2 - k_s x1) / m.
///  - aided_differentiator: as differentiator, but the force-balance acceleration is fed
///                    to the differentiator as the known part of x1'', so its Lipschitz bound
///                    only covers the force-balance error (unknown load force / m, noise).
///  - observer:       (default) kinematic observer (kinematic_observer.hpp) of position,
///                    velocity and acceleration bias, driven by the force-balance acceleration;
///                    x3 = force balance + bias estimate.
/// The differentiators are sampled sliding-mode algorithms: their velocity chatters with an
/// amplitude of about lambda0 L T, which the model-based laws multiply by |theta2|/g0 (about
/// 37 V per m/s for the rig). tests/control and docs/controllers.md show that with L large
/// enough to cover a 1000 N load step the loop is no longer usable; hence the observer default.
/// The force balance ignores the external force F_L: under a load force the differentiator
/// modes' acceleration estimate is offset by F_L/m; the observer's bias state removes it.

#include <array>
#include <cstdint>
#include <string_view>

#include "hydrosteer/control/backstepping_errors.hpp"
#include "hydrosteer/control/kinematic_observer.hpp"
#include "hydrosteer/control/levant_differentiator.hpp"
#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {

enum class StateAcquisition : std::uint8_t {
  kIdeal = 0,
  kDifferentiator = 1,
  kAidedDifferentiator = 2,
  kObserver = 3,
};

inline constexpr std::array<std::string_view, 4> kStateAcquisitionNames{
    "ideal", "differentiator", "aided_differentiator", "observer"};

class StateEstimator {
 public:
  /// Throws std::invalid_argument for a non-positive period or Lipschitz constant.
  StateEstimator(StateAcquisition mode, double lipschitz_m_per_s2,
                 double observer_bandwidth_rad_per_s, const model::PlantParameters& nominal,
                 double control_period_s);

  void reset() noexcept {
    differentiator_.reset();
    observer_.reset();
    last_drift_m_per_s2_ = 0.0;
  }

  /// One sample; allocation-free. In ideal mode the result may be non-finite (rig data).
  [[nodiscard]] StateEstimate update(const Measurement& m) noexcept;

  /// A period without a usable sample (dropped, NaN, out of range): the time update alone,
  /// so the estimator stays on the sampling grid instead of skipping a period. The observer
  /// predicts with the force-balance acceleration of its last good sample (the held pressures
  /// of a zero-order hold); the differentiators integrate z1 (and the aided one its known drift
  /// of the last good sample) without the sgn/sqrt correction. Ideal mode has no state. Before
  /// the first good sample there is nothing to predict. Allocation-free.
  void predict_through() noexcept;

  /// Nominal force-balance acceleration (A p_L - B v - k_s x) / m, m/s^2.
  [[nodiscard]] double force_balance_acceleration(double position_m, double velocity_m_per_s,
                                                  double load_pressure_Pa) const noexcept {
    return (area_m2_ * load_pressure_Pa - damping_N_s_per_m_ * velocity_m_per_s -
            stiffness_N_per_m_ * position_m) *
           inverse_mass_per_kg_;
  }

  [[nodiscard]] StateAcquisition mode() const noexcept { return mode_; }

  /// The estimator's memory (controller_state.hpp): the kinematic observer's {p, v, b} then the
  /// differentiator's {z0, z1}; the mode not selected leaves its entries untouched (inert).
  static constexpr std::size_t kStateSize = 5;
  [[nodiscard]] std::array<double, kStateSize> state() const noexcept {
    const auto o = observer_.state();
    const auto d = differentiator_.state();
    return {o[0], o[1], o[2], d[0], d[1]};
  }
  void set_state(const std::array<double, kStateSize>& x) noexcept {
    observer_.set_state({x[0], x[1], x[2]});
    differentiator_.set_state({x[3], x[4]});
  }

 private:
  StateAcquisition mode_;
  LevantDifferentiator differentiator_;
  KinematicObserver observer_;
  double last_drift_m_per_s2_ = 0.0;  ///< force-balance acceleration of the last good sample
  double area_m2_;
  double damping_N_s_per_m_;
  double stiffness_N_per_m_;
  double inverse_mass_per_kg_;
};

}  // namespace hydrosteer::control
