#include "hydrosteer/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "hydrosteer/control/any_controller.hpp"

namespace hydrosteer::sim {

namespace {

// --- cross-field rules ----------------------------------------------------------------------------

void check_frequency_band(std::vector<FieldError>& errors, const std::string& prefix, double min_Hz,
                          double max_Hz) {
  if (max_Hz < min_Hz) {
    errors.push_back({prefix + ".max_frequency_Hz", max_Hz,
                      fmt::format("must be >= min_frequency_Hz ({:g} Hz)", min_Hz)});
  }
}

void check_reference(std::vector<FieldError>& errors, const ReferenceSpec& spec,
                     const std::string& prefix) {
  if (const auto* m = std::get_if<MultiSineSpec>(&spec)) {
    check_frequency_band(errors, prefix, m->min_frequency_Hz, m->max_frequency_Hz);
  }
}

}  // namespace

std::vector<FieldError> validate(const Scenario& s) {
  std::vector<FieldError> errors;
  const auto plant_errors = [&](const model::PlantParameters& plant, const std::string& where) {
    for (auto e : model::validate(plant)) {
      // model::validate prefixes the section in both key and message; the location carries
      // the key, so the message keeps only what is wrong.
      const std::string prefix = e.key + " ";
      if (e.message.rfind(prefix, 0) == 0) e.message = e.message.substr(prefix.size());
      e.key = where + "." + e.key;
      errors.push_back(std::move(e));
    }
  };
  plant_errors(s.plant, "plant");
  if (s.design_plant) plant_errors(*s.design_plant, "controller.design_plant");
  const std::pair<const char*, const ChannelParameters*> channels[] = {
      {"position", &s.sensors.position},
      {"pressure1", &s.sensors.pressure1},
      {"pressure2", &s.sensors.pressure2}};
  const double period_s = s.simulation.control_period_s;
  const auto check_delay = [&](const std::string& key, int whole, double delay_s) {
    if (!(period_s > 0.0) || delay_s == 0.0) return;
    const double periods = static_cast<double>(whole) + delay_s / period_s;
    if (!(periods <= static_cast<double>(kMaxDelayPeriods))) {
      errors.push_back({key, delay_s,
                        fmt::format("the delay is {:g} control periods of {:g} s in all; at most "
                                    "{} are allowed",
                                    periods, period_s, kMaxDelayPeriods)});
    }
  };
  for (const auto& [name, channel] : channels) {
    check_delay(fmt::format("sensors.{}.delay_s", name), channel->delay_samples, channel->delay_s);
    if (!(channel->max_value > channel->min_value)) {
      errors.push_back({fmt::format("sensors.{}.max_value", name), channel->max_value,
                        fmt::format("must exceed min_value ({:g})", channel->min_value)});
    } else if (std::abs(channel->offset) > channel->max_value - channel->min_value) {
      errors.push_back({fmt::format("sensors.{}.offset", name), channel->offset,
                        fmt::format("|offset| must not exceed the channel's span "
                                    "max_value - min_value = {:g}",
                                    channel->max_value - channel->min_value)});
    }
  }
  check_delay("actuator.delay_s", 0, s.actuator.delay_s);
  // The run's settings and D/A: the rules the Simulator's constructor applies, from the one
  // place that states them.
  for (auto& e : validate(s.simulation, s.actuator)) errors.push_back(std::move(e));
  const auto& sim = s.simulation;
  const double half_stroke = 0.5 * s.plant.cylinder.stroke_m;
  if (std::abs(sim.initial_position_m) > half_stroke) {
    errors.push_back({"simulation.initial_position_m", sim.initial_position_m,
                      fmt::format("must lie inside the stroke, [{:g}, {:g}] m", -half_stroke,
                                  half_stroke)});
  }
  check_reference(errors, s.reference, "reference");
  if (s.open_loop) check_reference(errors, s.open_loop_input.voltage, "open_loop");
  if (const auto* r = std::get_if<RandomForceSpec>(&s.disturbance.profile)) {
    check_frequency_band(errors, "disturbance", r->min_frequency_Hz, r->max_frequency_Hz);
  }
  if (!(s.disturbance.off_s > s.disturbance.on_s)) {
    errors.push_back({"disturbance.off_s", s.disturbance.off_s,
                      fmt::format("must exceed on_s ({:g} s)", s.disturbance.on_s)});
  } else if (std::holds_alternative<RandomForceSpec>(s.disturbance.profile)) {
    // The random force is scaled to its amplitude over the part of its window inside the run
    // (sim::build_disturbance): that part must not be empty.
    const double start = std::max(0.0, s.disturbance.on_s);
    const double end = std::min(sim.duration_s, s.disturbance.off_s);
    if (!(end > start)) {
      errors.push_back({"disturbance.on_s", s.disturbance.on_s,
                        fmt::format("the random force's window [on_s, off_s) = [{:g}, {:g}) s "
                                    "has no part inside the run [0, duration_s = {:g}] s",
                                    s.disturbance.on_s, s.disturbance.off_s, sim.duration_s)});
    }
  }
  if (s.identify) {
    for (auto& e : validate_identify(s)) errors.push_back(std::move(e));
  }
  if (!s.open_loop) {
    // A command limit beyond what the D/A can put out cannot be right (1e6 V was accepted).
    const double dac_range_V = std::max(std::abs(s.actuator.min_voltage_V),
                                        std::abs(s.actuator.max_voltage_V));
    std::visit(
        [&](const auto& g) {
          if constexpr (requires { g.output_limit_V; }) {
            if (g.output_limit_V > dac_range_V) {
              errors.push_back({"controller.output_limit_V", g.output_limit_V,
                                fmt::format("must not exceed the D/A's range, max(|{:g}|, |{:g}|) "
                                            "= {:g} V (actuator.min_voltage_V, max_voltage_V)",
                                            s.actuator.min_voltage_V, s.actuator.max_voltage_V,
                                            dac_range_V)});
            }
          }
        },
        s.controller);
    // The controller's own rules at the scenario's control period, as its constructor
    // checks them.
    for (auto e : control::validate(s.controller, sim.control_period_s)) {
      const std::string own = e.key + " ";
      if (e.message.rfind(own, 0) == 0) e.message = e.message.substr(own.size());
      e.key = "controller." + e.key;
      errors.push_back(std::move(e));
    }
  }
  return errors;
}

}  // namespace hydrosteer::sim
