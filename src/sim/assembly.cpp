#include "hydrosteer/sim/assembly.hpp"

#include <algorithm>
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

Assembly::Assembly(Scenario scenario, const LoadedInputs& inputs,
                   ReferenceIntegratorFactory reference_integrator)
    : scenario_(std::move(scenario)),
      reference_(build_reference(scenario_.reference, scenario_.simulation.duration_s,
                                 inputs.reference)),
      disturbance_(build_disturbance(scenario_.disturbance, scenario_.simulation.duration_s,
                                     inputs.force)),
      reference_integrator_(reference_integrator) {
  if (scenario_.open_loop) {
    open_loop_voltage_.emplace(build_reference(scenario_.open_loop_input.voltage,
                                               scenario_.simulation.duration_s,
                                               inputs.open_loop_voltage));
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
