#include "hydrosteer/sim/identify_spec.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/scenario_fields.hpp"

namespace hydrosteer::sim {

double si_factor(TimeUnit unit) noexcept { return unit == TimeUnit::kMillisecond ? 1.0e-3 : 1.0; }

double si_factor(LengthUnit unit) noexcept {
  switch (unit) {
    case LengthUnit::kMillimetre: return 1.0e-3;
    case LengthUnit::kMicrometre: return 1.0e-6;
    case LengthUnit::kMetre: break;
  }
  return 1.0;
}

double si_factor(VoltageUnit unit) noexcept { return unit == VoltageUnit::kMillivolt ? 1.0e-3 : 1.0; }

double si_factor(PressureUnit unit) noexcept {
  switch (unit) {
    case PressureUnit::kKilopascal: return 1.0e3;
    case PressureUnit::kMegapascal: return 1.0e6;
    case PressureUnit::kBar: return 1.0e5;
    case PressureUnit::kPsi: return 6894.757293168361;  // 1 lbf/in^2 in Pa (exact definition)
    case PressureUnit::kPascal: break;
  }
  return 1.0;
}

const IdentifiableParameter* identifiable_parameter(std::string_view key) noexcept {
  for (const auto& p : kIdentifiableParameters) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

namespace {

/// Sensor channels whose delay is the latency.
constexpr std::array<ChannelParameters SensorParameters::*, 3> kLatencyChannels{
    &SensorParameters::position, &SensorParameters::pressure1, &SensorParameters::pressure2};

}  // namespace

double latency_periods(const Scenario& scenario) {
  // Whole periods (delay_samples) plus the fraction inside one (delay_s, sensors.hpp).
  const auto periods = [&](const ChannelParameters& c) {
    return static_cast<double>(c.delay_samples) + c.delay_s / scenario.simulation.control_period_s;
  };
  const ChannelParameters& first = scenario.sensors.*kLatencyChannels[0];
  for (const auto channel : kLatencyChannels) {
    const ChannelParameters& c = scenario.sensors.*channel;
    if (c.delay_samples != first.delay_samples || c.delay_s != first.delay_s) {
      throw std::invalid_argument(fmt::format(
          "{} needs one delay on every sensor channel; sensors.position: {} periods + {:g} s, "
          "sensors.pressure1: {} + {:g} s, sensors.pressure2: {} + {:g} s",
          kLatencyKey, scenario.sensors.position.delay_samples, scenario.sensors.position.delay_s,
          scenario.sensors.pressure1.delay_samples, scenario.sensors.pressure1.delay_s,
          scenario.sensors.pressure2.delay_samples, scenario.sensors.pressure2.delay_s));
    }
  }
  return periods(first);
}

void set_latency_periods(Scenario& scenario, double periods) {
  constexpr double kMaxDelay = 10000.0;  // Describe<ChannelParameters>'s delay_samples bound
  if (!(periods >= 0.0) || periods > kMaxDelay) {
    throw std::invalid_argument(fmt::format(
        "{} = {:g}: the sensors' delay must lie within 0 to {:g} control periods", kLatencyKey,
        periods, kMaxDelay));
  }
  // Whole periods in delay_samples, the fraction of one in delay_s (the sensors' delay line
  // reads between samples for it).
  const double whole = std::floor(periods);
  const double fraction_s = (periods - whole) * scenario.simulation.control_period_s;
  for (const auto channel : kLatencyChannels) {
    (scenario.sensors.*channel).delay_samples = static_cast<int>(whole);
    (scenario.sensors.*channel).delay_s = fraction_s;
  }
}

ResolvedFreeParameter resolve_free_parameter(const Scenario& scenario,
                                             const FreeParameterSpec& spec) {
  ResolvedFreeParameter out;
  out.key = spec.key;
  Bounds admissible;
  if (spec.key == kLatencyKey) {
    out.unit = "control periods";
    out.start = latency_periods(scenario);
    admissible = Bounds{0.0, 10000.0};
  } else {
    const ScenarioField field = find_scenario_field(scenario, spec.key);  // throws, did-you-mean
    Scenario copy = scenario;
    out.unit = field.unit;
    out.start = field.ref(copy);
    admissible = field.bounds;
  }
  out.admissible = admissible;
  if (spec.has_bounds()) {
    out.lower = spec.lower;
    out.upper = spec.upper;
  } else if (const auto* known = identifiable_parameter(spec.key)) {
    const double scale = known->relative ? std::abs(out.start) : 1.0;
    out.lower = known->lower * scale;
    out.upper = known->upper * scale;
  } else {
    throw std::invalid_argument(fmt::format(
        "{} has no default interval: give its bounds (in the rig file `{} = [LO, HI]` under "
        "[identify.free], on the command line --free {}=LO:HI)",
        spec.key, spec.key, spec.key));
  }
  if (!(out.lower < out.upper) || !std::isfinite(out.lower) || !std::isfinite(out.upper)) {
    throw std::invalid_argument(fmt::format("{}: the interval [{:g}, {:g}] {} must be finite "
                                            "with lower < upper",
                                            spec.key, out.lower, out.upper, out.unit));
  }
  if (!admissible.contains(out.lower) || !admissible.contains(out.upper)) {
    throw std::invalid_argument(fmt::format("{}: the interval [{:g}, {:g}] {} must lie in the "
                                            "key's admissible values {}",
                                            spec.key, out.lower, out.upper, out.unit,
                                            admissible.describe()));
  }
  if (!(out.start >= out.lower && out.start <= out.upper)) {
    throw std::invalid_argument(fmt::format(
        "{}: the rig file's value {:g} {} (where the fit starts) lies outside the interval "
        "[{:g}, {:g}]",
        spec.key, out.start, out.unit, out.lower, out.upper));
  }
  return out;
}

std::vector<FieldError> validate_identify(const Scenario& scenario) {
  std::vector<FieldError> errors;
  const IdentifySpec& spec = *scenario.identify;
  for (std::size_t i = 0; i < spec.free.size(); ++i) {
    const std::string key = "identify.free." + spec.free[i].key;
    for (std::size_t j = 0; j < i; ++j) {
      if (spec.free[j].key == spec.free[i].key) {
        errors.push_back({key, 0.0, "is freed twice"});
      }
    }
    try {
      (void)resolve_free_parameter(scenario, spec.free[i]);
    } catch (const std::invalid_argument& e) {
      std::string message = e.what();
      const std::string own = spec.free[i].key + ": ";
      if (message.rfind(own, 0) == 0) message = message.substr(own.size());
      errors.push_back({key, spec.free[i].lower, message});
    }
  }
  if (spec.replay == ReplayMode::kClosedLoop && scenario.open_loop) {
    errors.push_back({"identify.replay", 0.0,
                      "'closed_loop' needs the rig's [controller]; this scenario is open loop "
                      "([open_loop]): set replay = 'open_loop'"});
  }
  if (spec.replay == ReplayMode::kClosedLoop && spec.columns.reference.empty()) {
    errors.push_back({"identify.columns.reference", 0.0,
                      "'closed_loop' replay runs the controller on the log's reference: name "
                      "its column"});
  }
  if (spec.duration_s > 0.0 && spec.duration_s < spec.segment_s) {
    errors.push_back({"identify.duration_s", spec.duration_s,
                      fmt::format("must be 0 (the whole log) or at least one segment "
                                  "(segment_s = {:g} s)",
                                  spec.segment_s)});
  }
  return errors;
}

}  // namespace hydrosteer::sim
