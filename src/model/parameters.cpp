#include "hydrosteer/model/parameters.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/model/cylinder.hpp"

namespace hydrosteer {

std::string Bounds::describe() const {
  const auto end = [](double value) {
    if (value == std::numeric_limits<double>::infinity()) return std::string("inf");
    if (value == -std::numeric_limits<double>::infinity()) return std::string("-inf");
    return fmt::format("{:g}", value);
  };
  // An infinite end is never attained: always an open bracket there.
  const bool lower_excluded = lower_open || lower == -std::numeric_limits<double>::infinity();
  const bool upper_excluded = upper_open || upper == std::numeric_limits<double>::infinity();
  return fmt::format("{}{}, {}{}", lower_excluded ? '(' : '[', end(lower), end(upper),
                     upper_excluded ? ')' : ']');
}

}  // namespace hydrosteer

namespace hydrosteer::model {

namespace {
template <class Struct>
void append_prefixed(std::vector<FieldError>& out, std::string_view section, const Struct& s) {
  for (auto& error : validate_fields(s)) {
    error.key = std::string(section) + "." + error.key;
    error.message = std::string(section) + "." + error.message;
    out.push_back(std::move(error));
  }
}
}  // namespace

std::vector<FieldError> validate(const PlantParameters& p) {
  std::vector<FieldError> errors;
  append_prefixed(errors, "fluid", p.fluid);
  append_prefixed(errors, "cylinder", p.cylinder);
  append_prefixed(errors, "load", p.load);
  append_prefixed(errors, "valve", p.valve);
  if (!errors.empty()) return errors;  // cross-field rules assume each field is sane

  if (p.fluid.return_pressure_Pa >= p.fluid.supply_pressure_Pa) {
    errors.push_back({"fluid.return_pressure_Pa", p.fluid.return_pressure_Pa,
                      fmt::format("fluid.return_pressure_Pa must be below supply_pressure_Pa "
                                  "({:g} Pa)",
                                  p.fluid.supply_pressure_Pa)});
  }
  if (p.fluid.cavitation_pressure_Pa >= p.fluid.return_pressure_Pa) {
    errors.push_back({"fluid.cavitation_pressure_Pa", p.fluid.cavitation_pressure_Pa,
                      "fluid.cavitation_pressure_Pa must be below return_pressure_Pa"});
  }
  const double dead = cylinder::dead_volume_m3(p.cylinder);
  if (dead <= 0.0) {
    errors.push_back(
        {"cylinder.stroke_m", p.cylinder.stroke_m,
         fmt::format("cylinder.stroke_m must be below total_volume_m3 / piston_area_m2 = {:g} m "
                     "so each chamber keeps a dead volume at its end stop",
                     p.cylinder.total_volume_m3 / p.cylinder.piston_area_m2)});
  }
  // The end stop must hold the stall force (p_s - p_r) A with a static penetration well inside
  // the dead volume, or a saturated valve could push the piston "through" its chamber (volume
  // <= 0). A quarter of the dead length leaves room for the impact overshoot as well.
  const double stall_force = (p.fluid.supply_pressure_Pa - p.fluid.return_pressure_Pa) *
                             p.cylinder.piston_area_m2;
  const double dead_length = dead / p.cylinder.piston_area_m2;
  if (dead > 0.0 && stall_force / p.load.end_stop_stiffness_N_per_m > 0.25 * dead_length) {
    errors.push_back(
        {"load.end_stop_stiffness_N_per_m", p.load.end_stop_stiffness_N_per_m,
         fmt::format("load.end_stop_stiffness_N_per_m must be >= {:g} N/m so the stall force "
                     "{:g} N compresses the stop by less than a quarter of the dead length "
                     "{:g} m",
                     4.0 * stall_force / dead_length, stall_force, dead_length)});
  }
  if (p.load.static_friction_N < p.load.coulomb_friction_N) {
    errors.push_back({"load.static_friction_N", p.load.static_friction_N,
                      fmt::format("load.static_friction_N must be >= coulomb_friction_N ({:g} N)",
                                  p.load.coulomb_friction_N)});
  }
  // The static valve has no spool velocity (x_v = k_xv u): a limit there would be ignored.
  if (p.valve.spool_velocity_limit_m_per_s > 0.0 &&
      p.valve.dynamics != ValveDynamics::kSecondOrder) {
    errors.push_back({"valve.spool_velocity_limit_m_per_s", p.valve.spool_velocity_limit_m_per_s,
                      "valve.spool_velocity_limit_m_per_s needs valve.dynamics = 'second_order' "
                      "(the static valve's spool has no velocity); set it to 0 or choose the "
                      "second-order spool"});
  }
  return errors;
}

void require_valid(const PlantParameters& parameters) {
  const auto errors = validate(parameters);
  if (errors.empty()) return;
  std::string message = "invalid plant parameters:";
  for (const auto& e : errors) message += "\n  " + e.message + fmt::format(" (got {:g})", e.value);
  throw std::invalid_argument(message);
}

std::string_view to_string(ValveDynamics dynamics) noexcept {
  switch (dynamics) {
    case ValveDynamics::kStatic: return "static";
    case ValveDynamics::kSecondOrder: return "second_order";
  }
  return "unknown";
}

}  // namespace hydrosteer::model
