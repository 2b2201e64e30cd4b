#pragma once
/// \file
/// SUNDIALS CVODE (BDF, Newton with a dense direct solver) as the plant's accuracy reference.
/// Not real-time: it allocates at construction and is re-initialised at every control instant,
/// because the zero-order-held command is discontinuous there.

#include <memory>

#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/disturbance.hpp"

namespace hydrosteer::sim {

class CvodeIntegrator {
 public:
  CvodeIntegrator(const model::Plant& plant, const Disturbance& disturbance,
                  double relative_tolerance, double absolute_tolerance_scale);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Integrates from t0 to t1 with the command held; returns false if CVODE failed.
  [[nodiscard]] bool advance(model::PlantState& state, double t0_s, double t1_s,
                             double command_V) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hydrosteer::sim
