#include "hydrosteer/model/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "hydrosteer/model/cylinder.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/valve.hpp"

namespace hydrosteer::model {

namespace {
/// Phase samples per period for the amplitude search: 0.1 degree resolution keeps the sampled
/// minimum within 1e-6 (relative) of the true one (the bound is smooth in the phase).
constexpr int kPhaseSamples = 3600;

/// K = K_v u_max: load flow per sqrt(Pa) at full opening, m^3/(s sqrt(Pa)).
double full_opening_gain(const PlantParameters& p) noexcept {
  return load_flow_gain(p) * p.valve.max_control_voltage_V;
}

double usable_pressure(const PlantParameters& p) noexcept {
  return p.fluid.supply_pressure_Pa - p.fluid.return_pressure_Pa;
}
}  // namespace

double available_load_flow_m3_per_s(const PlantParameters& p, double load_pressure_Pa,
                                    double direction) noexcept {
  const double sign = direction > 0.0 ? 1.0 : (direction < 0.0 ? -1.0 : 0.0);
  const double radicand = usable_pressure(p) - sign * load_pressure_Pa;
  return radicand > 0.0 ? full_opening_gain(p) * std::sqrt(radicand) : 0.0;
}

double max_sine_amplitude_m(const PlantParameters& p, double frequency_Hz) noexcept {
  const double w = 2.0 * std::numbers::pi * frequency_Hz;
  const double area = p.cylinder.piston_area_m2;
  const double ctp = total_leakage(p.cylinder);
  const double k2 = full_opening_gain(p) * full_opening_gain(p);
  const double ps = usable_pressure(p);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kPhaseSamples; ++i) {
    const double phase = 2.0 * std::numbers::pi * static_cast<double>(i) / kPhaseSamples;
    // Unit-amplitude motion x = sin(phase) and the load pressure it needs (eq. 4).
    const double x = std::sin(phase);
    const double v = w * std::cos(phase);
    const double a = -w * w * x;
    const double pressure = (p.load.mass_kg * a + p.load.viscous_damping_N_s_per_m * v +
                             p.load.stiffness_N_per_m * x) / area;
    const double flow = area * v + ctp * pressure;  // eq. (7) in steady flow
    if (pressure != 0.0) best = std::min(best, ps / std::abs(pressure));  // stall force
    if (flow == 0.0) continue;
    // q^2 X^2 + K^2 s P X - K^2 p_s <= 0: X below the positive root.
    const double sp = (flow > 0.0 ? 1.0 : -1.0) * pressure;
    const double qa = flow * flow;
    const double qb = k2 * sp;
    const double disc = std::sqrt(qb * qb + 4.0 * qa * k2 * ps);
    // The positive root in the form without cancellation: where the flow is tiny against the
    // pressure (a spring load without leakage at the turning point, q ~ 1e-16), -qb + disc
    // rounds to 0, and that 0 was the answer; 2 c / (b + disc) is the same root, accurate.
    const double root = qb > 0.0 ? 2.0 * k2 * ps / (qb + disc) : (disc - qb) / (2.0 * qa);
    best = std::min(best, root);
  }
  return best;
}

double laminar_pressure_rate_per_s(const PlantParameters& p, double chamber_volume_m3) noexcept {
  // Slope of the laminar blend Q = C sqrt(dp_t) (5/4 r - 1/4 r^3) at r = 0: 5/4 C / sqrt(dp_t).
  const double edge_slope = 1.25 * valve::edge_flow_gain(p.valve, p.fluid) *
                            p.valve.max_spool_travel_m /
                            std::sqrt(p.valve.laminar_transition_pressure_Pa);
  const double leakage =
      p.cylinder.internal_leakage_m3_per_s_Pa + p.cylinder.external_leakage_m3_per_s_Pa;
  return p.fluid.bulk_modulus_Pa / chamber_volume_m3 * (edge_slope + leakage);
}

double spool_stiffness_per_s(const ValveParameters& valve) noexcept {
  if (valve.dynamics == ValveDynamics::kStatic) return 0.0;
  const double wn = valve.natural_frequency_rad_per_s;
  const double zeta = valve.damping_ratio;
  return zeta >= 1.0 ? wn * (zeta + std::sqrt(zeta * zeta - 1.0)) : wn;
}

double rk4_max_step_s(double lambda_real_per_s, double lambda_imag_per_s) noexcept {
  const std::complex<double> lambda(lambda_real_per_s, lambda_imag_per_s);
  const double magnitude = std::abs(lambda);
  if (!(lambda_real_per_s < 0.0) || !std::isfinite(magnitude)) {
    return std::numeric_limits<double>::infinity();  // not a decaying mode: no step bound here
  }
  const std::complex<double> direction = lambda / magnitude;
  const auto stable = [&](double r) {
    const std::complex<double> z = r * direction;
    return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))) <= 1.0;
  };
  // The region's boundary is beyond |z| = 2.6 and within 3 for every left-half-plane ray;
  // stable on [0, r] up to the first crossing, found by a scan then bisection.
  constexpr double kScanStep = 1.0e-3;
  double inside = 0.0;
  while (stable(inside + kScanStep) && inside < 4.0) inside += kScanStep;
  double outside = inside + kScanStep;
  for (int i = 0; i < 60 && outside - inside > 1.0e-12 * outside; ++i) {
    const double mid = 0.5 * (inside + outside);
    (stable(mid) ? inside : outside) = mid;
  }
  return inside / magnitude;
}

PlantCapability assess_plant(const PlantParameters& p) {
  PlantCapability c{};
  const double area = p.cylinder.piston_area_m2;
  c.rated_flow_m3_per_s = valve::rated_flow_m3_per_s(p.valve, p.fluid, kRatedValveDrop_Pa);
  c.no_load_flow_m3_per_s = available_load_flow_m3_per_s(p, 0.0, 1.0);
  c.max_no_load_velocity_m_per_s = c.no_load_flow_m3_per_s / area;
  c.max_force_N = usable_pressure(p) * area;
  // Hydraulic spring of both chambers at the centre, 4 beta A^2 / V_t, in parallel with k_s.
  const double hydraulic_stiffness =
      4.0 * p.fluid.bulk_modulus_Pa * area * area / p.cylinder.total_volume_m3;
  c.hydraulic_natural_frequency_rad_per_s =
      std::sqrt((hydraulic_stiffness + p.load.stiffness_N_per_m) / p.load.mass_kg);
  // 2 zeta omega_h = -theta_3 (eq. 8): the s^2 coefficient of the linearised cubic.
  const DesignModel design = DesignModel::from(p);
  c.hydraulic_damping_ratio =
      -design.theta3_per_s / (2.0 * c.hydraulic_natural_frequency_rad_per_s);
  c.max_amplitude_at_1Hz_m = max_sine_amplitude_m(p, 1.0);
  c.dead_volume_m3 = cylinder::dead_volume_m3(p.cylinder);
  c.laminar_eigenvalue_centred_per_s =
      laminar_pressure_rate_per_s(p, cylinder::centred_chamber_volume_m3(p.cylinder));
  c.laminar_eigenvalue_at_end_stop_per_s = laminar_pressure_rate_per_s(p, c.dead_volume_m3);
  c.rk4_max_step_centred_s = kRk4RealStabilityLimit / c.laminar_eigenvalue_centred_per_s;
  c.rk4_max_step_at_end_stop_s = kRk4RealStabilityLimit / c.laminar_eigenvalue_at_end_stop_per_s;
  c.spool_eigenvalue_per_s = spool_stiffness_per_s(p.valve);
  c.rk4_max_step_spool_s = std::numeric_limits<double>::infinity();
  if (c.spool_eigenvalue_per_s > 0.0) {
    const double wn = p.valve.natural_frequency_rad_per_s, zeta = p.valve.damping_ratio;
    c.rk4_max_step_spool_s =
        zeta >= 1.0 ? kRk4RealStabilityLimit / c.spool_eigenvalue_per_s
                    : rk4_max_step_s(-zeta * wn, wn * std::sqrt(1.0 - zeta * zeta));
  }
  return c;
}

}  // namespace hydrosteer::model
