#pragma once
/// \file
/// How far a fast configuration's piston position strays from the tight-tolerance CVODE
/// reference of the same closed-loop run (same sensors' noise seed, same controller), so every
/// closed-loop figure is printed next to the accuracy it was measured at.

#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "hydrosteer/sim/simulator.hpp"
#include "support/nominal.hpp"

namespace hydrosteer::bench {

/// Records the true piston position at every control instant (storage reserved up front).
struct PositionRecorder {
  std::vector<double> position_m;
  void on_tick(const sim::TickRecord& record, std::span<const double>) noexcept {
    if (position_m.size() < position_m.capacity()) position_m.push_back(record.state.position());
  }
};

/// Max |x_fast(t_k) - x_cvode(t_k)| over the run, m. `make_controller()` returns a fresh
/// controller; CVODE runs at relative tolerance 1e-10 (the library's reference setting).
template <class MakeController>
[[nodiscard]] double max_deviation_from_cvode_m(NominalOptions options,
                                                MakeController make_controller) {
  const auto positions = [&](const NominalOptions& o) {
    sim::Simulator simulator = make_nominal_simulator(o);
    PositionRecorder recorder;
    recorder.position_m.reserve(static_cast<std::size_t>(simulator.period_count() + 1));
    auto controller = make_controller();
    const sim::RunResult result = simulator.run(controller, recorder);
    return std::pair{result.ok(), std::move(recorder.position_m)};
  };
  const auto [fast_ok, fast] = positions(options);
  options.integrator = sim::PlantIntegrator::kCvode;
  const auto [reference_ok, reference] = positions(options);
  if (!fast_ok || !reference_ok || fast.size() != reference.size()) return NAN;
  double deviation = 0.0;
  for (std::size_t i = 0; i < fast.size(); ++i) {
    deviation = std::max(deviation, std::abs(fast[i] - reference[i]));
  }
  return deviation;
}

}  // namespace hydrosteer::bench
