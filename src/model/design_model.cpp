#include "hydrosteer/model/design_model.hpp"

#include "hydrosteer/model/valve.hpp"

namespace hydrosteer::model {

double load_flow_gain(const PlantParameters& p) noexcept {
  return p.valve.discharge_coefficient * p.valve.area_gradient_m *
         valve::spool_gain_m_per_V(p.valve) / std::sqrt(p.fluid.density_kg_per_m3);
}

double total_leakage(const CylinderParameters& c) noexcept {
  return c.internal_leakage_m3_per_s_Pa + 0.5 * c.external_leakage_m3_per_s_Pa;
}

DesignModel DesignModel::from(const PlantParameters& p) noexcept {
  const double beta = p.fluid.bulk_modulus_Pa;
  const double area = p.cylinder.piston_area_m2;
  const double vt = p.cylinder.total_volume_m3;
  const double m = p.load.mass_kg;
  const double b = p.load.viscous_damping_N_s_per_m;
  const double ks = p.load.stiffness_N_per_m;
  const double ctp = total_leakage(p.cylinder);
  const double h = 4.0 * beta / vt;  // hydraulic capacitance factor 4 beta / V_t, Pa/m^3

  DesignModel model;
  model.theta1_per_s3 = -h * ctp * ks / m;
  model.theta2_per_s2 = -(ks / m + h * (ctp * b + area * area) / m);
  model.theta3_per_s = -(b / m + h * ctp);
  model.input_gain_coefficient = h * area * load_flow_gain(p) / m;
  // Return pressure shifts the radicand: Q_L = K_v u sqrt(p_s - p_r - sgn(u) p_L).
  model.supply_pressure_Pa = p.fluid.supply_pressure_Pa - p.fluid.return_pressure_Pa;
  model.force_coefficient_per_kg_s = -h * ctp / m;
  model.inverse_mass_per_kg = 1.0 / m;
  return model;
}

}  // namespace hydrosteer::model
