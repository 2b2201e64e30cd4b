#pragma once
/// \file
/// How far a fast configuration's piston position strays from the tight-tolerance CVODE
/// reference, so every closed-loop figure is printed next to the accuracy it was measured at.
///
/// Two measures, because a closed loop with a discontinuous law is not a well-posed accuracy
/// test on its own:
///  - plant-step error: the fast run's own command sequence u_0..u_K-1 replayed open loop
///    through the CVODE plant (same t_k, same zero-order hold, same force). This is the
///    integration error of the plant step, the quantity the 1 um requirement is about.
///  - loop deviation: the whole closed loop rerun with CVODE. With a sliding-mode law
///    (sgn(s)) and quantised converters, any perturbation -- a 1e-12 difference in the plant
///    step -- flips sgn(s) or an A/D level at some tick, and the two loops then chatter
///    differently: this deviation measures the loop's sensitivity, and does not shrink with
///    the step.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "hydrosteer/sim/simulator.hpp"
#include "support/nominal.hpp"

namespace hydrosteer::bench {

/// Records the true position and the applied voltage at every control instant.
struct PositionAndCommandRecorder {
  std::vector<double> position_m;
  std::vector<double> applied_voltage_V;
  void on_tick(const sim::TickRecord& record, std::span<const double>) {
    position_m.push_back(record.state.position());
    applied_voltage_V.push_back(record.applied_voltage_V);
  }
};

struct ReferenceDeviation {
  double plant_step_m = NAN;  ///< max |x_fast - x_CVODE| along the same commands
  double loop_m = NAN;        ///< max |x_fast - x_CVODE| of the two closed loops
};

template <class MakeController>
[[nodiscard]] PositionAndCommandRecorder record_run(const NominalOptions& options,
                                                    MakeController& make_controller,
                                                    bool& ok) {
  sim::Simulator simulator = make_nominal_simulator(options);
  PositionAndCommandRecorder recorder;
  auto controller = make_controller();
  ok = simulator.run(controller, recorder).ok();
  return recorder;
}

/// Both deviations for one configuration; CVODE at the library's reference tolerance.
template <class MakeController>
[[nodiscard]] ReferenceDeviation deviation_from_cvode(NominalOptions options,
                                                      MakeController make_controller) {
  ReferenceDeviation deviation;
  bool fast_ok = false;
  const PositionAndCommandRecorder fast = record_run(options, make_controller, fast_ok);
  options.integrator = sim::PlantIntegrator::kCvode;
  bool loop_ok = false;
  const PositionAndCommandRecorder loop = record_run(options, make_controller, loop_ok);
  if (!fast_ok || !loop_ok || fast.position_m.size() != loop.position_m.size()) return deviation;

  deviation.loop_m = 0.0;
  for (std::size_t k = 0; k < fast.position_m.size(); ++k) {
    deviation.loop_m = std::max(deviation.loop_m, std::abs(fast.position_m[k] - loop.position_m[k]));
  }

  // Open-loop replay, starting from the state Simulator::run starts from.
  sim::Simulator reference = make_nominal_simulator(options);
  const model::Plant& plant = reference.plant();
  model::PlantState x = plant.rest_state(reference.settings().initial_position_m);
  plant.constrain(x, model::PlantInput{0.0, 0.0});
  deviation.plant_step_m = 0.0;
  for (std::size_t k = 0; k + 1 < fast.position_m.size(); ++k) {
    if (!reference.advance_plant(x, static_cast<std::int64_t>(k), fast.applied_voltage_V[k])) {
      deviation.plant_step_m = NAN;
      break;
    }
    deviation.plant_step_m =
        std::max(deviation.plant_step_m, std::abs(x.position() - fast.position_m[k + 1]));
  }
  return deviation;
}

}  // namespace hydrosteer::bench
