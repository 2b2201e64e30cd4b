#pragma once
/// \file
/// The one assembly: a validated scenario plus its loaded inputs becomes a simulator and a
/// controller. `simulate`, `reproduce`, tuning, the benchmarks, the tests and the real-time
/// runtime all build their runs here, so the same file always gives the same run.
///
///   - the true plant is `scenario.plant`; the controller is designed on
///     `sim::design_plant(scenario)` (`[controller.design_plant]`, absent: the true plant);
///   - the controller runs at `scenario.simulation.control_period_s`, the simulator's period;
///   - references and disturbances are built from their specs once, here; a CSV spec takes
///     the samples the io layer read when it loaded the file (`LoadedInputs`), nothing here
///     touches a file.
///
/// The stiff reference integrator (settings.integrator = "cvode") is not part of the sim layer:
/// the caller hands its factory in (hydrosteer::cvode::make_integrator; analysis and io do), and
/// without one a cvode scenario is refused when the simulator is built.
///
/// Construction is the configure step: it may allocate and throws std::invalid_argument for a
/// spec it cannot build (CSV samples missing). `simulator()` and `controller()` build fresh
/// objects each call, so runs of one assembly are independent and bit-identical.

#include <optional>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/sim/open_loop.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::sim {

/// Samples for a scenario's CSV specs, read by the io layer when it loads the scenario.
struct LoadedInputs {
  std::optional<SampledReference> reference;          ///< for a CsvReferenceSpec reference
  std::optional<SampledForce> force;                  ///< for a CsvForceSpec disturbance
  std::optional<SampledReference> open_loop_voltage;  ///< for a CsvReferenceSpec open-loop input
};

/// Builds the reference from its spec; a CsvReferenceSpec takes `loaded` (throws
/// std::invalid_argument when it is missing). Multi-sines are scaled over [0, horizon_s].
[[nodiscard]] Reference build_reference(const ReferenceSpec& spec, double horizon_s,
                                        const std::optional<SampledReference>& loaded);
/// Builds the disturbance; random forces are scaled over their window (clipped to the run).
[[nodiscard]] Disturbance build_disturbance(const DisturbanceSpec& spec, double horizon_s,
                                            const std::optional<SampledForce>& loaded);

class Assembly {
 public:
  /// Builds the reference, the disturbance and (open loop) the voltage profile once.
  explicit Assembly(Scenario scenario, const LoadedInputs& inputs = {},
                    ReferenceIntegratorFactory reference_integrator = nullptr);

  [[nodiscard]] const Scenario& scenario() const noexcept { return scenario_; }
  [[nodiscard]] const Reference& reference() const noexcept { return reference_; }
  [[nodiscard]] const Disturbance& disturbance() const noexcept { return disturbance_; }
  /// The plant the controllers are designed on (sim::design_plant of the scenario).
  [[nodiscard]] const model::PlantParameters& design_plant() const noexcept {
    return sim::design_plant(scenario_);
  }

  /// A fresh simulator of the true plant (throws std::invalid_argument for bad settings).
  [[nodiscard]] Simulator simulator() const;
  /// The controller `config` describes, designed on design_plant() at the scenario's control
  /// period (control::make_controller; throws std::invalid_argument for rejected gains).
  [[nodiscard]] control::AnyController controller(const control::ControllerConfig& config) const;
  /// The scenario's own controller.
  [[nodiscard]] control::AnyController controller() const { return controller(scenario_.controller); }
  /// The open-loop voltage player of an open-loop scenario (throws std::logic_error otherwise).
  [[nodiscard]] OpenLoopVoltage open_loop() const;

 private:
  Scenario scenario_;
  Reference reference_;
  Disturbance disturbance_;
  std::optional<Reference> open_loop_voltage_;
  ReferenceIntegratorFactory reference_integrator_;
};

}  // namespace hydrosteer::sim
