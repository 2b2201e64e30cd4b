#pragma once
// Closed-loop runs on the simulated rig for the controller tests: the built-in plant with its
// default (Table 1, corrected) parameters, the rig's sensors, 1 kHz, and a feasible reference.

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/sim/closed_loop.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::control::testing {

/// Tracking statistics after the start-up transient (the reference starts at full velocity
/// while the piston is at rest).
struct TrackingStats {
  double max_abs_error_m = 0.0;
  double rms_error_m = 0.0;
  long saturated_ticks = 0;
  long faults = 0;
  double max_abs_voltage_V = 0.0;
  std::vector<std::vector<double>> signals;  ///< per tick, if recording
  std::vector<double> times_s;
  std::vector<double> errors_m;
};

struct TrackingRecorder {
  double settle_s = 1.0;
  bool record = false;
  TrackingStats stats;
  double sum_squares = 0.0;
  long count = 0;
  void on_tick(const sim::TickRecord& tick, std::span<const double> signals) {
    const double error = tick.reference.position_m - tick.state.position();
    if (record) {
      stats.signals.emplace_back(signals.begin(), signals.end());
      stats.times_s.push_back(tick.time_s);
      stats.errors_m.push_back(error);
    }
    if (tick.command.fault != Fault::kNone) ++stats.faults;
    if (tick.time_s < settle_s) return;
    stats.max_abs_error_m = std::max(stats.max_abs_error_m, std::abs(error));
    stats.max_abs_voltage_V = std::max(stats.max_abs_voltage_V, std::abs(tick.command.voltage_V));
    sum_squares += error * error;
    ++count;
    if (tick.command.saturated) ++stats.saturated_ticks;
  }
  TrackingStats finish() {
    stats.rms_error_m = count > 0 ? std::sqrt(sum_squares / static_cast<double>(count)) : 0.0;
    return stats;
  }
};

struct RunOptions {
  model::PlantParameters plant{};
  sim::Reference reference = sim::SineReference{0.02, 1.0, 0.0, 0.0};
  sim::Disturbance disturbance{};
  double duration_s = 4.0;
  bool ideal_sensors = false;
  double settle_s = 1.0;
  bool record = false;
};

inline sim::Simulator make_simulator(const RunOptions& o) {
  sim::SimulationSettings settings;
  settings.duration_s = o.duration_s;
  sim::SensorParameters sensors;
  sensors.ideal = o.ideal_sensors;
  return sim::Simulator(model::Plant(o.plant), o.reference, o.disturbance, sensors,
                        sim::ActuatorParameters{}, settings);
}

/// Runs `config` (designed on the default nominal plant) on the plant of `o`.
inline TrackingStats run_tracking(const ControllerConfig& config, const RunOptions& o = {}) {
  sim::Simulator simulator = make_simulator(o);
  AnyController controller =
      make_controller(config, model::PlantParameters{}, simulator.settings().control_period_s);
  TrackingRecorder recorder;
  recorder.settle_s = o.settle_s;
  recorder.record = o.record;
  const sim::RunResult result = sim::run_closed_loop(simulator, controller, recorder);
  TrackingStats stats = recorder.finish();
  if (!result.ok()) stats.max_abs_error_m = std::numeric_limits<double>::infinity();
  return stats;
}

}  // namespace hydrosteer::control::testing
