#include "hydrosteer/sim/assembly.hpp"

#include "hydrosteer/sim/run_budget.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>

namespace hydrosteer::sim {

Reference build_reference(const ReferenceSpec& spec, double horizon_s,
                          const std::optional<SampledReference>& loaded) {
  return std::visit(
      [&](const auto& s) -> Reference {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, MultiSineSpec>) {
          return MultiSineReference::make(s.peak_amplitude_m, s.min_frequency_Hz,
                                          s.max_frequency_Hz, s.components, s.seed, horizon_s);
        } else if constexpr (std::is_same_v<T, CsvReferenceSpec>) {
          if (!loaded) {
            throw std::invalid_argument("reference '" + s.path +
                                        "' is a CSV file: its samples must be loaded first");
          }
          return *loaded;
        } else {
          return s;  // analytic kinds are their own spec
        }
      },
      spec);
}

Disturbance build_disturbance(const DisturbanceSpec& spec, double horizon_s,
                              const std::optional<SampledForce>& loaded) {
  Disturbance disturbance;
  disturbance.on_s = spec.on_s;
  disturbance.off_s = spec.off_s;
  disturbance.profile = std::visit(
      [&](const auto& s) -> ForceProfile {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, RandomForceSpec>) {
          const double start = std::max(0.0, spec.on_s);
          const double end = std::min(horizon_s, spec.off_s);
          return RandomForce::make(s.amplitude_N, s.min_frequency_Hz, s.max_frequency_Hz,
                                   s.components, s.seed, start, end);
        } else if constexpr (std::is_same_v<T, CsvForceSpec>) {
          if (!loaded) {
            throw std::invalid_argument("force '" + s.path +
                                        "' is a CSV file: its samples must be loaded first");
          }
          return *loaded;
        } else {
          return s;
        }
      },
      spec.profile);
  return disturbance;
}

namespace {

/// K as the Simulator computes it (sim::whole_periods), or -1 when the settings are ones the
/// Simulator refuses (it reports them when it is built; the table is then not built).
std::int64_t period_count(const SimulationSettings& settings) noexcept {
  return whole_periods(settings.duration_s, settings.control_period_s).value_or(-1);
}

std::shared_ptr<const TabulatedReference> tabulate(Reference reference,
                                                   const SimulationSettings& settings) {
  const std::int64_t periods = period_count(settings);
  return std::make_shared<const TabulatedReference>(std::move(reference),
                                                    settings.control_period_s, periods,
                                                    periods >= 0);
}

/// Equal horizons (NaN is never equal: a NaN horizon is built, and refused, as from scratch;
/// -0.0 and 0.0 are both refused by the Simulator).
bool same_value(double a, double b) noexcept { return a == b; }

}  // namespace

Assembly::Assembly(Scenario scenario, const LoadedInputs& inputs,
                   ReferenceIntegratorFactory reference_integrator)
    : scenario_(std::move(scenario)),
      reference_(tabulate(build_reference(scenario_.reference, scenario_.simulation.duration_s,
                                          inputs.reference),
                          scenario_.simulation)),
      disturbance_(build_disturbance(scenario_.disturbance, scenario_.simulation.duration_s,
                                     inputs.force)),
      reference_integrator_(reference_integrator) {
  if (scenario_.open_loop) {
    open_loop_voltage_.emplace(build_reference(scenario_.open_loop_input.voltage,
                                               scenario_.simulation.duration_s,
                                               inputs.open_loop_voltage));
  }
}

Assembly::Assembly(const Assembly& base, Scenario varied)
    : scenario_(std::move(varied)), reference_integrator_(base.reference_integrator_) {
  const Scenario& from = base.scenario_;
  const SimulationSettings& settings = scenario_.simulation;
  const bool same_horizon = same_value(settings.duration_s, from.simulation.duration_s);
  const bool same_instants =
      same_horizon && same_value(settings.control_period_s, from.simulation.control_period_s);
  // No loaded samples here: a CSV spec equal to the base's reuses the base's build, and one
  // that differs makes build_* throw (its samples were never loaded).
  reference_ = same_instants && scenario_.reference == from.reference
                   ? base.reference_
                   : tabulate(build_reference(scenario_.reference, settings.duration_s, {}),
                              settings);
  disturbance_ = same_horizon && scenario_.disturbance == from.disturbance
                     ? base.disturbance_
                     : build_disturbance(scenario_.disturbance, settings.duration_s, {});
  if (scenario_.open_loop) {
    if (from.open_loop && base.open_loop_voltage_ && same_horizon &&
        scenario_.open_loop_input.voltage == from.open_loop_input.voltage) {
      open_loop_voltage_ = base.open_loop_voltage_;
    } else {
      open_loop_voltage_.emplace(
          build_reference(scenario_.open_loop_input.voltage, settings.duration_s, {}));
    }
  }
}

Simulator Assembly::simulator() const {
  return Simulator(model::Plant(scenario_.plant), reference_, disturbance_, scenario_.sensors,
                   scenario_.actuator, scenario_.simulation, reference_integrator_);
}

control::AnyController Assembly::controller(const control::ControllerConfig& config) const {
  return control::make_controller(config, design_plant(), scenario_.simulation.control_period_s);
}

OpenLoopVoltage Assembly::open_loop() const {
  if (!open_loop_voltage_) {
    throw std::logic_error("Assembly::open_loop: the scenario is closed loop");
  }
  return OpenLoopVoltage(*open_loop_voltage_, scenario_.plant.valve.max_control_voltage_V,
                         scenario_.simulation.control_period_s);
}

}  // namespace hydrosteer::sim
