// The paper's controller on the paper's rig, as a library user writes it: ABSMC-DO (Section 3)
// with its published gains follows a 20 mm, 1 Hz sine on the plant of Table 1 (as corrected) for
// 2 s at 1 kHz. Links hydrosteer::control and hydrosteer::sim only (Eigen and fmt).
#include <cmath>
#include <cstdio>

#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hs = hydrosteer;

// Records the tracking error e = x - x_d at each control instant (the simulator hands every
// instant to its observer; this one keeps only the sums it needs).
struct TrackingError {
  double sum_squares_m2 = 0.0;
  double peak_abs_m = 0.0;
  long ticks = 0;
  void on_tick(const hs::sim::TickRecord& tick, std::span<const double> /*signals*/) noexcept {
    const double e_m = tick.state.position() - tick.reference.position_m;
    sum_squares_m2 += e_m * e_m;
    peak_abs_m = std::fmax(peak_abs_m, std::fabs(e_m));
    ++ticks;
  }
};

int main() {
  const hs::model::PlantParameters rig;  // Table 1, corrected (docs/model.md)
  hs::sim::SimulationSettings settings;  // T_c = 1 ms, RK4 with adaptive sub-steps
  settings.duration_s = 2.0;
  const hs::sim::SineReference reference{.amplitude_m = 0.02, .frequency_Hz = 1.0};

  hs::sim::Simulator simulator(hs::model::Plant{rig}, reference, hs::sim::Disturbance{},
                               hs::sim::SensorParameters{}, hs::sim::ActuatorParameters{},
                               settings);
  // Designed on the nominal plant (here the true one); validates the gains, may allocate.
  hs::control::AbsmcDo controller(hs::control::AbsmcDoGains{}, rig, settings.control_period_s);

  TrackingError error;
  const hs::sim::RunResult result = simulator.run(controller, error);
  std::printf("run: %s, %ld control instants\n", hs::sim::to_string(result.status), error.ticks);
  std::printf("tracking error: RMS %.4f mm, peak %.4f mm\n",
              1e3 * std::sqrt(error.sum_squares_m2 / static_cast<double>(error.ticks)),
              1e3 * error.peak_abs_m);
  return result.ok() ? 0 : 1;
}
