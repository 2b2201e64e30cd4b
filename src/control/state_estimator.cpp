#include "hydrosteer/control/state_estimator.hpp"

#include <stdexcept>

namespace hydrosteer::control {

StateEstimator::StateEstimator(StateAcquisition mode, double lipschitz_m_per_s2,
                               double observer_bandwidth_rad_per_s,
                               const model::PlantParameters& nominal, double control_period_s)
    : mode_(mode),
      differentiator_(lipschitz_m_per_s2, control_period_s),
      observer_(observer_bandwidth_rad_per_s, control_period_s),
      area_m2_(nominal.cylinder.piston_area_m2),
      damping_N_s_per_m_(nominal.load.viscous_damping_N_s_per_m),
      stiffness_N_per_m_(nominal.load.stiffness_N_per_m),
      inverse_mass_per_kg_(1.0 / nominal.load.mass_kg) {
  if (!(control_period_s > 0.0) || !is_finite(control_period_s)) {
    throw std::invalid_argument("control period must be finite and > 0 s");
  }
  if (!(lipschitz_m_per_s2 > 0.0) || !is_finite(lipschitz_m_per_s2)) {
    throw std::invalid_argument(
        "differentiator_lipschitz_m_per_s2 must lie in (0, inf) m/s^2");
  }
  if (!(observer_bandwidth_rad_per_s > 0.0) || !is_finite(observer_bandwidth_rad_per_s)) {
    throw std::invalid_argument("observer_bandwidth_rad_per_s must lie in (0, inf) rad/s");
  }
  if (!(nominal.load.mass_kg > 0.0)) {
    throw std::invalid_argument("nominal load.mass_kg must be > 0 kg");
  }
}

StateEstimate StateEstimator::update(const Measurement& m) noexcept {
  StateEstimate x;
  x.position_m = m.position_m;
  const double load_pressure_Pa = m.pressure1_Pa - m.pressure2_Pa;
  switch (mode_) {
    case StateAcquisition::kIdeal:
      x.velocity_m_per_s = m.true_velocity_m_per_s;
      x.acceleration_m_per_s2 = m.true_acceleration_m_per_s2;
      return x;
    case StateAcquisition::kDifferentiator:
      x.velocity_m_per_s = differentiator_.update(m.position_m);
      break;
    case StateAcquisition::kObserver: {
      observer_.correct(m.position_m);
      x.velocity_m_per_s = observer_.velocity();
      x.acceleration_m_per_s2 =
          force_balance_acceleration(m.position_m, x.velocity_m_per_s, load_pressure_Pa) +
          observer_.bias();
      // The measured position is kept as x1 (the controller's error is the sensor's); the
      // prediction uses the force balance, which the held pressures fix for this period.
      last_drift_m_per_s2_ = x.acceleration_m_per_s2 - observer_.bias();
      observer_.predict(last_drift_m_per_s2_);
      return x;
    }
    case StateAcquisition::kAidedDifferentiator: {
      // The known part of x1'' uses the differentiator's current prediction of the velocity
      // (z1 advanced to t_k at the previous sample).
      const double w = force_balance_acceleration(m.position_m, differentiator_.derivative(),
                                                  load_pressure_Pa);
      last_drift_m_per_s2_ = w;
      x.velocity_m_per_s = differentiator_.update(m.position_m, w);
      break;
    }
  }
  x.acceleration_m_per_s2 =
      force_balance_acceleration(m.position_m, x.velocity_m_per_s, load_pressure_Pa);
  return x;
}

void StateEstimator::predict_through() noexcept {
  switch (mode_) {
    case StateAcquisition::kIdeal:
      return;
    case StateAcquisition::kDifferentiator:
      differentiator_.predict(0.0);
      return;
    case StateAcquisition::kAidedDifferentiator:
      differentiator_.predict(last_drift_m_per_s2_);
      return;
    case StateAcquisition::kObserver:
      observer_.predict(last_drift_m_per_s2_);
      return;
  }
}

}  // namespace hydrosteer::control
