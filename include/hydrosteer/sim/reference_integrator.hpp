#pragma once
/// \file
/// The stiff, variable-step reference integrator the simulator uses when
/// `SimulationSettings::integrator` is `kCvode`. The sim layer only knows this interface; the
/// SUNDIALS CVODE implementation lives in the `hydrosteer::cvode` component
/// (hydrosteer/cvode/cvode_integrator.hpp), so a program that links only hydrosteer::sim does
/// not link SUNDIALS. Whoever assembles a run passes the factory to the Simulator.

#include <memory>

#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/disturbance.hpp"

namespace hydrosteer::sim {

class ReferenceIntegrator {
 public:
  virtual ~ReferenceIntegrator() = default;
  ReferenceIntegrator() = default;
  ReferenceIntegrator(const ReferenceIntegrator&) = delete;
  ReferenceIntegrator& operator=(const ReferenceIntegrator&) = delete;

  /// Integrates `plant` from t0 to t1 with `command_V` held and `disturbance` acting (the force
  /// seen from inside the period, Disturbance::evaluate_in_step). Returns false on failure.
  /// The plant and the disturbance are passed on every call and never stored, so the object
  /// that owns them (the Simulator) may move.
  [[nodiscard]] virtual bool advance(const model::Plant& plant, const Disturbance& disturbance,
                                     model::PlantState& state, double t0_s, double t1_s,
                                     double command_V) noexcept = 0;
};

/// Builds a reference integrator with the given relative tolerance; throws on invalid input.
using ReferenceIntegratorFactory =
    std::unique_ptr<ReferenceIntegrator> (*)(double relative_tolerance);

}  // namespace hydrosteer::sim
