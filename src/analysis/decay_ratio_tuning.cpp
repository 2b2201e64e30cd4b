#include "hydrosteer/analysis/decay_ratio_tuning.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/analysis/experiment.hpp"

namespace hydrosteer::analysis {

namespace {

/// Records the piston position at every control instant.
struct PositionRecorder {
  std::vector<double> positions_m;
  void on_tick(const sim::TickRecord& tick, std::span<const double>) noexcept {
    if (positions_m.size() < positions_m.capacity()) positions_m.push_back(tick.state.position());
  }
};

}  // namespace

StepOscillation measure_oscillation(std::span<const double> y, double final_value,
                                    double period_s, double min_overshoot) {
  StepOscillation out;
  std::size_t found = 0;
  double first_time = 0.0;
  for (std::size_t i = 1; i + 1 < y.size(); ++i) {
    const bool local_max = y[i] > y[i - 1] && y[i] >= y[i + 1];
    if (!local_max || y[i] <= final_value + min_overshoot) continue;
    const double overshoot = y[i] - final_value;
    if (found == 0) {
      out.first_overshoot_m = overshoot;
      first_time = static_cast<double>(i) * period_s;
      found = 1;
    } else {
      out.second_overshoot_m = overshoot;
      out.period_s = static_cast<double>(i) * period_s - first_time;
      found = 2;
      break;
    }
  }
  out.has_two_peaks = found == 2;
  if (out.has_two_peaks) out.decay_ratio = out.first_overshoot_m / out.second_overshoot_m;
  return out;
}

StepOscillation proportional_step_oscillation(const model::PlantParameters& plant,
                                              const sim::SimulationSettings& settings,
                                              const DecayRatioTuningOptions& options,
                                              double gain_V_per_m) {
  sim::SimulationSettings run_settings = settings;
  run_settings.duration_s = options.duration_s;
  sim::Scenario scenario;
  scenario.plant = plant;
  scenario.sensors.ideal = options.ideal_sensors;
  scenario.simulation = run_settings;
  scenario.reference = sim::SmoothStepReference{options.step_height_m, 0.0,
                                                options.step_time_constant_s,
                                                run_settings.initial_position_m};
  control::ProportionalGains gains;
  gains.proportional_V_per_m = gain_V_per_m;
  gains.output_limit_V = plant.valve.max_control_voltage_V;
  scenario.controller = gains;
  const Experiment assembly = make_experiment(scenario);
  sim::Simulator simulator = assembly.simulator();
  auto controller = std::get<control::Proportional>(assembly.controller());
  PositionRecorder recorder;
  recorder.positions_m.reserve(static_cast<std::size_t>(simulator.period_count() + 1));
  const sim::RunResult result = simulator.run(controller, recorder);
  if (!result.ok()) {
    StepOscillation diverged;
    diverged.has_two_peaks = true;  // unstable: growing oscillation
    diverged.decay_ratio = 0.0;
    return diverged;
  }
  return measure_oscillation(recorder.positions_m,
                             run_settings.initial_position_m + options.step_height_m,
                             run_settings.control_period_s,
                             options.min_overshoot_fraction * options.step_height_m);
}

control::PidGains attenuation_curve_pid(double decay_gain_V_per_m, double oscillation_period_s,
                                        const control::PidGains& base) {
  // Attenuation-curve table, PID row: delta = 0.8 delta_s, T_i = 0.3 T_s, T_d = 0.1 T_s.
  constexpr double kBandFactor = 0.8;
  constexpr double kIntegralFactor = 0.3;
  constexpr double kDerivativeFactor = 0.1;
  control::PidGains pid = base;
  pid.proportional_V_per_m = decay_gain_V_per_m / kBandFactor;
  const double ti = kIntegralFactor * oscillation_period_s;
  const double td = kDerivativeFactor * oscillation_period_s;
  pid.integral_V_per_m_s = pid.proportional_V_per_m / ti;
  pid.derivative_V_s_per_m = pid.proportional_V_per_m * td;
  return pid;
}

DecayRatioTuningResult tune_pid_by_decay_ratio(const model::PlantParameters& plant,
                                               const sim::SimulationSettings& settings,
                                               const DecayRatioTuningOptions& options) {
  if (!(options.min_gain_V_per_m > 0.0) || !(options.max_gain_V_per_m > options.min_gain_V_per_m)) {
    throw std::invalid_argument("decay-ratio tuning: need 0 < min_gain_V_per_m < max_gain_V_per_m");
  }
  if (!(options.target_decay_ratio > 1.0)) {
    throw std::invalid_argument("decay-ratio tuning: target_decay_ratio must be > 1");
  }
  if (!(options.step_height_m > 0.0) || !(options.duration_s > 0.0)) {
    throw std::invalid_argument("decay-ratio tuning: step_height_m and duration_s must be > 0");
  }
  // "Too damped" means no second peak or a ratio above the target; the ratio falls as k_p rises.
  const auto too_damped = [&](const StepOscillation& o) {
    return !o.has_two_peaks || o.decay_ratio > options.target_decay_ratio;
  };
  DecayRatioTuningResult result;
  // Bracket by a geometric scan (factor 1.5), then bisect in log(k_p).
  double low = options.min_gain_V_per_m;
  double high = 0.0;
  for (double k = low; k <= options.max_gain_V_per_m; k *= 1.5) {
    ++result.iterations;
    if (too_damped(proportional_step_oscillation(plant, settings, options, k))) {
      low = k;
    } else {
      high = k;
      break;
    }
  }
  if (high == 0.0) {
    throw std::runtime_error("decay-ratio tuning: no gain in the bracket reaches a 4:1 decay");
  }
  StepOscillation best;
  double best_gain = high;
  while (result.iterations < options.max_iterations) {
    ++result.iterations;
    const double mid = std::sqrt(low * high);
    const StepOscillation o = proportional_step_oscillation(plant, settings, options, mid);
    if (o.has_two_peaks && std::abs(o.decay_ratio / options.target_decay_ratio - 1.0) <=
                               options.ratio_tolerance) {
      best = o;
      best_gain = mid;
      result.converged = true;
      break;
    }
    if (too_damped(o)) {
      low = mid;
    } else {
      high = mid;
      best = o;
      best_gain = mid;
    }
    if (high / low < 1.0 + 1.0e-6) break;
  }
  result.decay_gain_V_per_m = best_gain;
  result.period_s = best.period_s;
  result.decay_ratio = best.decay_ratio;
  if (result.converged) result.pid = attenuation_curve_pid(best_gain, best.period_s);
  return result;
}

}  // namespace hydrosteer::analysis
