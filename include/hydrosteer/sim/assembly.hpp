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
///
/// Campaigns (many runs of one base scenario with a few values varied): build the base once,
/// then each run's assembly from it,
///
///   const sim::Assembly base(base_scenario, inputs, &cvode::make_integrator);
///   for each run:  const sim::Assembly run(base, varied_scenario);   // about 1 us
///
/// which reuses what the base built (the reference with its table of r(t_k), the disturbance,
/// the open-loop voltage) whenever the varied scenario's spec of it and the horizon it depends
/// on are unchanged, and builds it from the varied spec otherwise. The result is bit-identical
/// to `Assembly(varied_scenario, inputs, factory)` (tests/analysis/assembly_reuse_test.cpp):
/// what is reused was built from equal specs by the same code.

#include <memory>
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

  /// The assembly of `varied` (a variation of base.scenario()), reusing base's built parts:
  ///   - the reference (and its r(t_k) table) when varied.reference == base's and the duration
  ///     and control period are bit-equal;
  ///   - the disturbance when varied.disturbance == base's and the duration is bit-equal;
  ///   - the open-loop voltage when varied is open loop with an equal spec and duration;
  /// anything else is built from `varied` (a CSV spec that differs from the base's throws
  /// std::invalid_argument: its samples were loaded for the base's spec only). The reference
  /// integrator factory is the base's. Specs compare with ==, field by field (so -0.0 == 0.0:
  /// a sign of zero is the one variation that counts as unchanged). Bit-identical to building
  /// `varied` from scratch; costs a scenario copy and no configure-time scan when nothing the
  /// scans depend on varies.
  Assembly(const Assembly& base, Scenario varied);

  [[nodiscard]] const Scenario& scenario() const noexcept { return scenario_; }
  [[nodiscard]] const Reference& reference() const noexcept { return reference_->reference(); }
  /// The reference with its samples at the control instants, shared by every simulator this
  /// assembly builds (and by assemblies built from it that reuse it).
  [[nodiscard]] const std::shared_ptr<const TabulatedReference>& tabulated_reference() const noexcept {
    return reference_;
  }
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
  std::shared_ptr<const TabulatedReference> reference_;  ///< never null
  Disturbance disturbance_;
  std::optional<Reference> open_loop_voltage_;
  ReferenceIntegratorFactory reference_integrator_;
};

}  // namespace hydrosteer::sim
