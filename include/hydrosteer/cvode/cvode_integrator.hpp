#pragma once
/// \file
/// SUNDIALS CVODE (BDF, Newton with a dense direct solver) as the plant's accuracy reference,
/// the `hydrosteer::cvode` component's implementation of sim::ReferenceIntegrator.
/// Not real-time: it allocates at construction and is re-initialised at every control instant,
/// because the zero-order-held command is discontinuous there.

#include <memory>

#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/disturbance.hpp"
#include "hydrosteer/sim/reference_integrator.hpp"

namespace hydrosteer::cvode {

class CvodeIntegrator final : public sim::ReferenceIntegrator {
 public:
  /// Throws std::invalid_argument for non-positive tolerances, std::runtime_error when CVODE
  /// cannot be set up.
  CvodeIntegrator(double relative_tolerance, double absolute_tolerance_scale);
  ~CvodeIntegrator() override;

  [[nodiscard]] bool advance(const model::Plant& plant, const sim::Disturbance& disturbance,
                             model::PlantState& state, double t0_s, double t1_s,
                             double command_V) noexcept override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The factory a run's assembler hands to sim::Simulator: CVODE with `relative_tolerance` and
/// absolute tolerances scaled to each state's magnitude.
[[nodiscard]] std::unique_ptr<sim::ReferenceIntegrator> make_integrator(double relative_tolerance);

}  // namespace hydrosteer::cvode
