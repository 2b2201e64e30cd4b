#include "hydrosteer/control/backstepping_core.hpp"

#include "hydrosteer/control/gain_validation.hpp"

#include <stdexcept>
#include <string>

#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

BacksteppingCore::BacksteppingCore(const BacksteppingGains& gains,
                                   const model::PlantParameters& nominal, double control_period_s,
                                   const MeasurementRange& range)
    : model_(model::DesignModel::from(nominal)),
      period_s_(control_period_s),
      range_(range),
      estimator_(gains.state_acquisition, gains.differentiator_lipschitz_m_per_s2,
                 gains.observer_bandwidth_rad_per_s, nominal, control_period_s),
      predictor_(
          (throw_if_invalid("backstepping", validate(predictor_settings(gains), control_period_s)),
           predictor_settings(gains)),
          nominal, control_period_s) {}

void BacksteppingCore::require_invertible_design_model(std::string_view law) const {
  if (!(model_.nominal_input_gain() > 0.0) || !is_finite(model_.nominal_input_gain())) {
    throw std::invalid_argument(std::string(law) +
                                ": the nominal plant has no positive input gain g_n");
  }
}

BacksteppingCore::Opening BacksteppingCore::open(const Measurement& m, const ReferenceSample& r,
                                                 const BacksteppingGains& gains) noexcept {
  Opening out;
  out.fault = screen(m, r, range_);
  if (out.fault != Fault::kNone) {
    estimator_.predict_through();  // stay on the sampling grid: no skipped period
    ++dropped_samples_;
    return out;
  }
  out.x = estimator_.update(m);
  if (!is_finite(out.x.velocity_m_per_s) || !is_finite(out.x.acceleration_m_per_s2)) {
    out.fault = Fault::kNonFiniteMeasurement;  // ideal mode without truth fields (no state)
    ++dropped_samples_;
    return out;
  }
  out.e = backstepping_errors(out.x, r, gains.k1_per_s, gains.k2_per_s);
  out.load_pressure_Pa = m.pressure1_Pa - m.pressure2_Pa;
  return out;
}

}  // namespace hydrosteer::control
