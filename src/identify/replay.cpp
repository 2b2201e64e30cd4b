#include "hydrosteer/identify/replay.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "segment_model.hpp"

namespace hydrosteer::identify {

namespace {

double channel_noise(const sim::ChannelParameters& c) {
  const double lsb =
      c.adc_bits > 0 ? (c.max_value - c.min_value) / std::ldexp(1.0, c.adc_bits) : 0.0;
  return std::sqrt(c.noise_std * c.noise_std + lsb * lsb / 12.0);
}

/// Records what the sensors read and the applied voltage, one row per tick, into a Replay
/// sized for the run (no allocation per tick).
struct ReplayRecorder {
  Replay* out;
  bool pressures;
  void on_tick(const sim::TickRecord& tick, std::span<const double>) noexcept {
    const auto k = static_cast<std::size_t>(tick.index);
    if (k >= out->position_m.size()) return;
    out->command_V[k] = tick.applied_voltage_V;
    out->position_m[k] = tick.measurement.position_m;
    if (pressures) {
      out->pressure1_Pa[k] = tick.measurement.pressure1_Pa;
      out->pressure2_Pa[k] = tick.measurement.pressure2_Pa;
    }
    out->rows = k + 1;
  }
};

double mean(std::span<const double> y) {
  double sum = 0.0;
  for (const double v : y) sum += v;
  return sum / static_cast<double>(y.size());
}

SignalFit fit_one(std::string_view name, std::string_view unit, std::span<const double> y,
                  std::span<const double> y_hat, double sigma) {
  const std::size_t n = std::min(y.size(), y_hat.size());
  y = y.first(n);
  const double m = mean(y);
  double error = 0.0, spread = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    error += (y[i] - y_hat[i]) * (y[i] - y_hat[i]);
    spread += (y[i] - m) * (y[i] - m);
  }
  SignalFit fit;
  fit.signal = std::string(name);
  fit.unit = std::string(unit);
  const double norm = std::sqrt(spread);
  fit.fit_percent = norm > 0.0 ? 100.0 * (1.0 - std::sqrt(error) / norm) : 0.0;
  fit.rms_difference = std::sqrt(error / static_cast<double>(n));
  fit.noise_cap_percent =
      norm > 0.0 ? 100.0 * (1.0 - sigma * std::sqrt(static_cast<double>(n)) / norm) : 0.0;
  fit.fraction_of_cap = fit.noise_cap_percent > 0.0 ? fit.fit_percent / fit.noise_cap_percent : 0.0;
  return fit;
}

}  // namespace

OutputNoise output_noise(const sim::SensorParameters& sensors) {
  OutputNoise n{channel_noise(sensors.position), channel_noise(sensors.pressure1),
                channel_noise(sensors.pressure2)};
  const auto require = [](double sigma, std::string_view channel) {
    if (!(sigma > 0.0)) {
      throw std::invalid_argument(fmt::format(
          "sensors.{0}: the fit weighs each measurement by its noise, and this channel has "
          "none (noise_std = 0 and adc_bits = 0): state the sensor's noise in "
          "sensors.{0}.noise_std",
          channel));
    }
  };
  require(n.position_m, "position");
  require(n.pressure1_Pa, "pressure1");
  require(n.pressure2_Pa, "pressure2");
  return n;
}

Replay replay(const sim::Scenario& model, const sim::ExperimentLog& log) {
  const std::size_t n = log.rows();
  if (n < 2) throw std::invalid_argument("a replay needs a log of at least two rows");
  const bool closed_loop =
      !model.identify || model.identify->replay == sim::ReplayMode::kClosedLoop;
  if (closed_loop && log.reference_m.empty()) {
    throw std::invalid_argument(
        "identify.replay = 'closed_loop' runs the controller on the log's reference, and the "
        "log has no reference column ([identify.columns] reference)");
  }
  sim::Scenario s = model;
  const double period = log.sample_period_s;
  s.simulation.control_period_s = period;
  s.simulation.duration_s = static_cast<double>(n - 1) * period;
  const double half_stroke = 0.5 * s.plant.cylinder.stroke_m;
  s.simulation.initial_position_m =
      std::clamp(log.position_m.front() - s.sensors.position.offset, -half_stroke, half_stroke);
  // The spool's own stiffness (the simulator's adaptive rule counts only the pressures).
  s.simulation.plant_substeps = std::max(
      s.simulation.plant_substeps, detail::spool_substeps(s.plant.valve, period, 2.5));
  s.simulation.max_plant_substeps =
      std::max(s.simulation.max_plant_substeps, s.simulation.plant_substeps);
  // The sensors' expected reading: no noise, no quantisation.
  for (sim::ChannelParameters* c : {&s.sensors.position, &s.sensors.pressure1, &s.sensors.pressure2}) {
    c->noise_std = 0.0;
    c->adc_bits = 0;
  }
  sim::LoadedInputs inputs;
  const sim::CsvReferenceSpec from_log{"(the log)", "(column)", period};
  if (closed_loop) {
    s.open_loop = false;
    s.reference = from_log;
    inputs.reference = sim::SampledReference{0.0, period, log.reference_m};
  } else {
    s.open_loop = true;
    s.open_loop_input.voltage = from_log;
    inputs.open_loop_voltage = sim::SampledReference{0.0, period, log.command_V};
  }
  const sim::Assembly assembly(s, inputs, &cvode::make_integrator);
  sim::Simulator simulator = assembly.simulator();
  Replay out;
  out.command_V.assign(n, 0.0);
  out.position_m.assign(n, 0.0);
  if (log.has_pressures()) {
    out.pressure1_Pa.assign(n, 0.0);
    out.pressure2_Pa.assign(n, 0.0);
  }
  ReplayRecorder recorder{&out, log.has_pressures()};
  sim::RunResult result;
  if (closed_loop) {
    auto controller = assembly.controller();
    result = std::visit([&](auto& c) { return simulator.run(c, recorder); }, controller);
  } else {
    auto player = assembly.open_loop();
    result = simulator.run(player, recorder);
  }
  out.status = result.status;
  return out;
}

std::vector<SignalFit> fit_signals(const sim::ExperimentLog& log, const Replay& replayed,
                                   const OutputNoise& noise) {
  const std::size_t n = std::min(log.rows(), replayed.rows);
  std::vector<SignalFit> fits;
  if (n < 2) return fits;
  const auto first = [n](const std::vector<double>& v) { return std::span<const double>(v).first(n); };
  fits.push_back(fit_one("position", "m", first(log.position_m), first(replayed.position_m),
                         noise.position_m));
  if (!log.reference_m.empty()) {
    std::vector<double> e(n), e_hat(n);
    for (std::size_t i = 0; i < n; ++i) {
      e[i] = log.reference_m[i] - log.position_m[i];
      e_hat[i] = log.reference_m[i] - replayed.position_m[i];
    }
    fits.push_back(fit_one("tracking_error", "m", e, e_hat, noise.position_m));
  }
  if (log.has_pressures() && !replayed.pressure1_Pa.empty()) {
    fits.push_back(fit_one("pressure1", "Pa", first(log.pressure1_Pa),
                           first(replayed.pressure1_Pa), noise.pressure1_Pa));
    fits.push_back(fit_one("pressure2", "Pa", first(log.pressure2_Pa),
                           first(replayed.pressure2_Pa), noise.pressure2_Pa));
    std::vector<double> pl(n), pl_hat(n);
    for (std::size_t i = 0; i < n; ++i) {
      pl[i] = log.pressure1_Pa[i] - log.pressure2_Pa[i];
      pl_hat[i] = replayed.pressure1_Pa[i] - replayed.pressure2_Pa[i];
    }
    fits.push_back(fit_one("load_pressure", "Pa", pl, pl_hat,
                           std::hypot(noise.pressure1_Pa, noise.pressure2_Pa)));
  }
  return fits;
}

}  // namespace hydrosteer::identify
