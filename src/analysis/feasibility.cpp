#include "hydrosteer/analysis/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/load.hpp"
#include "hydrosteer/sim/scan_grid.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::analysis {

namespace {
/// Sampling step of the demand scan, s. 0.1 ms resolves a 10 Hz component to 0.02 % of its
/// peak (1 - cos(pi f dt)), far below the margins the checks report.
constexpr double kScanStep_s = 1.0e-4;
constexpr double kLitresPerMinutePerM3PerS = 60.0e3;
constexpr double kMillimetresPerMetre = 1.0e3;
constexpr double kPascalPerMPa = 1.0e6;

const char* verdict(bool pass) { return pass ? "ok" : "FAIL"; }
}  // namespace

FeasibilityReport assess(const model::PlantParameters& p, const sim::Reference& reference,
                         const sim::Disturbance& disturbance, double horizon_s) {
  if (!(horizon_s > 0.0) || !std::isfinite(horizon_s)) {
    throw std::invalid_argument("feasibility horizon must be finite and > 0 s");
  }
  model::require_valid(p);
  FeasibilityReport report{};
  report.plant = model::assess_plant(p);
  const double area = p.cylinder.piston_area_m2;
  const double ctp = model::total_leakage(p.cylinder);
  const double usable_pressure = p.fluid.supply_pressure_Pa - p.fluid.return_pressure_Pa;

  ReferenceDemand& d = report.reference;
  double worst_time = 0.0, worst_required = 0.0, worst_available = 0.0, worst_pressure = 0.0;
  const sim::ScanGrid grid = sim::make_scan_grid(0.0, horizon_s, kScanStep_s);
  report.scan_step_s = grid.step_s;
  for (std::int64_t k = 0; k <= grid.intervals; ++k) {
    const double t = grid.time(k);
    const control::ReferenceSample r = sim::evaluate(reference, t);
    const double force = disturbance.evaluate(t).force_N;
    // Load pressure the motion needs (eq. 4 solved for p_L, with friction), and the load flow
    // that pressure and the velocity need (eq. 7 with p_L' neglected: quasi-steady).
    const double pressure =
        (p.load.mass_kg * r.acceleration_m_per_s2 +
         p.load.viscous_damping_N_s_per_m * r.velocity_m_per_s +
         p.load.stiffness_N_per_m * r.position_m + force +
         model::load::friction_force_N(r.velocity_m_per_s, p.load)) / area;
    const double flow = area * r.velocity_m_per_s + ctp * pressure;
    const double available = model::available_load_flow_m3_per_s(p, pressure, flow);
    double utilisation = 0.0;
    if (flow != 0.0) {
      utilisation = available > 0.0 ? std::abs(flow) / available
                                    : std::numeric_limits<double>::infinity();
    }
    d.peak_position_m = std::max(d.peak_position_m, std::abs(r.position_m));
    d.peak_velocity_m_per_s = std::max(d.peak_velocity_m_per_s, std::abs(r.velocity_m_per_s));
    d.peak_acceleration_m_per_s2 =
        std::max(d.peak_acceleration_m_per_s2, std::abs(r.acceleration_m_per_s2));
    d.peak_required_flow_m3_per_s = std::max(d.peak_required_flow_m3_per_s, std::abs(flow));
    d.peak_required_load_pressure_Pa =
        std::max(d.peak_required_load_pressure_Pa, std::abs(pressure));
    if (utilisation > d.valve_utilisation || k == 0) {
      d.valve_utilisation = std::max(d.valve_utilisation, utilisation);
      worst_time = t;
      worst_required = std::abs(flow);
      worst_available = available;
      worst_pressure = pressure;
    }
  }
  d.stroke_utilisation = d.peak_position_m / (0.5 * p.cylinder.stroke_m);
  const double force_utilisation = d.peak_required_load_pressure_Pa / usable_pressure;

  const bool valve_ok = d.valve_utilisation <= 1.0;
  const bool stroke_ok = d.stroke_utilisation <= 1.0;
  const bool force_ok = force_utilisation <= 1.0;
  report.feasible = valve_ok && stroke_ok && force_ok;

  const auto& c = report.plant;
  auto& out = report.findings;
  out.push_back(fmt::format(
      "plant: valve {:.1f} L/min at 7 MPa drop, {:.1f} L/min at full opening and no load; "
      "no-load speed {:.3f} m/s; stall force {:.1f} kN",
      c.rated_flow_m3_per_s * kLitresPerMinutePerM3PerS,
      c.no_load_flow_m3_per_s * kLitresPerMinutePerM3PerS, c.max_no_load_velocity_m_per_s,
      c.max_force_N * 1.0e-3));
  out.push_back(fmt::format(
      "plant: hydraulic natural frequency {:.1f} rad/s ({:.1f} Hz), damping ratio {:.4f}; "
      "dead volume {:.1f} cm^3 per chamber; largest 1 Hz sine the valve can follow: {:.1f} mm",
      c.hydraulic_natural_frequency_rad_per_s,
      c.hydraulic_natural_frequency_rad_per_s / (2.0 * std::numbers::pi), c.hydraulic_damping_ratio,
      c.dead_volume_m3 * 1.0e6, c.max_amplitude_at_1Hz_m * kMillimetresPerMetre));
  // The spool's mode is the same in every state: where it is stiffer than the pressures',
  // it bounds the step everywhere (an overdamped spool's fast pole).
  const bool spool_binds = c.rk4_max_step_spool_s < c.rk4_max_step_centred_s;
  out.push_back(fmt::format(
      "plant: stiffest pressure eigenvalue (open edge, laminar region) {:.0f} 1/s centred, "
      "{:.0f} 1/s at an end stop{}: RK4 is stable for plant steps up to {:.3f} ms centred, "
      "{:.1f} us at an end stop",
      c.laminar_eigenvalue_centred_per_s, c.laminar_eigenvalue_at_end_stop_per_s,
      spool_binds ? fmt::format("; the spool's mode (second order, {:g} rad/s, damping ratio "
                                "{:g}) is stiffer, {:.0f} 1/s",
                                p.valve.natural_frequency_rad_per_s, p.valve.damping_ratio,
                                c.spool_eigenvalue_per_s)
                  : std::string(),
      std::min(c.rk4_max_step_centred_s, c.rk4_max_step_spool_s) * 1.0e3,
      std::min(c.rk4_max_step_at_end_stop_s, c.rk4_max_step_spool_s) * 1.0e6));
  out.push_back(fmt::format(
      "{}: valve utilisation {:.2f}: worst at t = {:.4f} s, the reference needs {:.1f} L/min at "
      "p_L = {:.2f} MPa where the fully open valve delivers {:.1f} L/min{}",
      verdict(valve_ok), d.valve_utilisation, worst_time,
      worst_required * kLitresPerMinutePerM3PerS, worst_pressure / kPascalPerMPa,
      worst_available * kLitresPerMinutePerM3PerS,
      valve_ok ? "" : " (the valve saturates: the reference cannot be tracked)"));
  out.push_back(fmt::format(
      "{}: stroke utilisation {:.2f}: peak |r| = {:.1f} mm of +-{:.1f} mm usable stroke{}",
      verdict(stroke_ok), d.stroke_utilisation, d.peak_position_m * kMillimetresPerMetre,
      0.5 * p.cylinder.stroke_m * kMillimetresPerMetre,
      stroke_ok ? "" : " (the reference runs into the end stops)"));
  out.push_back(fmt::format(
      "{}: force utilisation {:.2f}: peak required load pressure {:.2f} MPa of {:.2f} MPa "
      "(peak velocity {:.3f} m/s, peak acceleration {:.2f} m/s^2)",
      verdict(force_ok), force_utilisation, d.peak_required_load_pressure_Pa / kPascalPerMPa,
      usable_pressure / kPascalPerMPa, d.peak_velocity_m_per_s, d.peak_acceleration_m_per_s2));
  if (grid.coarsened) {
    // Peaks of a sine of frequency f sampled every dt are found to within 1 - cos(pi f dt).
    out.push_back(fmt::format(
        "note: the demand was scanned every {:.3g} ms, not every {:.3g} ms, to keep the scan "
        "within {} samples over {:g} s: peaks of components above {:.3g} Hz may be "
        "underestimated by more than 1 %",
        grid.step_s * 1.0e3, kScanStep_s * 1.0e3, sim::kMaxScanIntervals, horizon_s,
        std::acos(0.99) / (std::numbers::pi * grid.step_s)));
  }
  out.push_back(report.feasible ? "conclusion: feasible, the actuator can follow the reference"
                                : "conclusion: NOT feasible, see the FAIL lines above");
  return report;
}

void assess_plant_step(FeasibilityReport& report, const sim::SimulationSettings& s) {
  if (s.integrator != sim::PlantIntegrator::kRk4) return;  // CVODE adapts; Euler is a study tool
  const model::PlantCapability& c = report.plant;
  // The modes stiff in every state bound every period's step; the end stop's pressures only
  // some periods' (the adaptive rule raises N there; docs/model.md, "Integration step").
  const bool spool = c.rk4_max_step_spool_s < c.rk4_max_step_centred_s;
  const double limit_s = std::min(c.rk4_max_step_centred_s, c.rk4_max_step_spool_s);
  const double stiffness = spool ? c.spool_eigenvalue_per_s : c.laminar_eigenvalue_centred_per_s;
  const int most = s.adaptive_substeps ? s.max_plant_substeps : s.plant_substeps;
  const double shortest_step_s = s.control_period_s / most;
  report.integration_stable = shortest_step_s <= limit_s;
  if (report.integration_stable && !spool) return;  // the pressures' usual case: nothing to say
  const double needed = std::ceil(s.control_period_s / limit_s);
  const std::string mode = spool ? fmt::format("the spool's mode ({:.0f} 1/s)", stiffness)
                                 : fmt::format("the centred pressures' mode ({:.0f} 1/s)", stiffness);
  const std::string line =
      report.integration_stable
          ? fmt::format("ok: plant step: {} needs RK4 steps up to {:.4g} ms, at least {:g} "
                        "sub-steps of every {:g} ms period; {}",
                        mode, limit_s * 1.0e3, needed, s.control_period_s * 1.0e3,
                        s.adaptive_substeps
                            ? fmt::format("the adaptive sub-step rule takes them (up to {})",
                                          s.max_plant_substeps)
                            : fmt::format("simulation.plant_substeps = {} gives {:.4g} ms",
                                          s.plant_substeps, shortest_step_s * 1.0e3))
          : fmt::format("FAIL: plant step: {} needs RK4 steps up to {:.4g} ms, at least {:g} "
                        "sub-steps of every {:g} ms period, but the run takes at most {} ({}): "
                        "RK4 would diverge; raise it to {:g} or more",
                        mode, limit_s * 1.0e3, needed, s.control_period_s * 1.0e3, most,
                        s.adaptive_substeps ? "simulation.max_plant_substeps"
                                            : "simulation.plant_substeps, adaptive_substeps off",
                        needed);
  // Before the conclusion, which assess wrote last.
  report.findings.insert(report.findings.end() - 1, line);
  if (!report.integration_stable && report.feasible) {
    report.feasible = false;
    report.findings.back() = "conclusion: NOT feasible, see the FAIL lines above";
  }
}

}  // namespace hydrosteer::analysis
