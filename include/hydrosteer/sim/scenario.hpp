#pragma once
/// \file
/// A scenario: everything that defines one closed-loop (or open-loop) run, as data.
/// The io layer loads it from TOML (`io/config.hpp`) and builds the simulator from it; the
/// paper's experiments are scenarios too (built in, and shipped under scenarios/).

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/parameter_limits.hpp"
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/model/parameters.hpp"
#include "hydrosteer/sim/identify_spec.hpp"
#include "hydrosteer/sim/reference.hpp"
#include "hydrosteer/sim/sensors.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::sim {

/// Multi-sine ("random sinusoid") as configured; built by MultiSineReference::make.
struct MultiSineSpec {
  double peak_amplitude_m = 0.02;
  double min_frequency_Hz = 0.2;
  double max_frequency_Hz = 1.0;
  int components = 5;
  std::uint64_t seed = 1;
  bool operator==(const MultiSineSpec&) const = default;
};

/// Reference read from a CSV file: one column of positions on a uniform grid.
struct CsvReferenceSpec {
  std::string path;
  std::string column = "position_m";
  double sample_period_s = 1.0e-3;
  bool operator==(const CsvReferenceSpec&) const = default;
};

using ReferenceSpec =
    std::variant<SineReference, MultiSineSpec, SmoothStepReference, RampReference, CsvReferenceSpec>;

/// Random force as configured; built by RandomForce::make over the window [on_s, off_s).
struct RandomForceSpec {
  double amplitude_N = 1000.0;
  double min_frequency_Hz = 0.5;
  double max_frequency_Hz = 5.0;
  int components = 8;
  std::uint64_t seed = 7;
  bool operator==(const RandomForceSpec&) const = default;
};

struct CsvForceSpec {
  std::string path;
  std::string column = "force_N";
  double sample_period_s = 1.0e-3;
  bool operator==(const CsvForceSpec&) const = default;
};

struct DisturbanceSpec {
  std::variant<NoForce, ConstantForce, RandomForceSpec, CsvForceSpec> profile = NoForce{};
  double on_s = -std::numeric_limits<double>::infinity();
  double off_s = std::numeric_limits<double>::infinity();
  bool operator==(const DisturbanceSpec&) const = default;
};

/// Open-loop voltage profile for system identification (instead of a controller).
struct OpenLoopSpec {
  ReferenceSpec voltage;  ///< the "position" of this signal is read as volts
};

struct Scenario {
  std::string name = "nominal";
  std::string description;
  model::PlantParameters plant;
  SensorParameters sensors;
  ActuatorParameters actuator;
  SimulationSettings simulation;
  ReferenceSpec reference = SineReference{};
  DisturbanceSpec disturbance;
  control::ControllerConfig controller = control::ProportionalGains{};
  /// The plant the controller is designed on (its nominal model: `[controller.design_plant]`).
  /// Absent: the true plant `plant`. Present: a full plant description; a file states only the
  /// keys that differ and the loader fills the others from `[plant]` (docs/configuration.md).
  /// The paper's 4.2.2 keeps the nominal 100 kg here while the true slider weighs 120 kg.
  std::optional<model::PlantParameters> design_plant;
  bool open_loop = false;
  OpenLoopSpec open_loop_input;
  /// `[identify]`: how logs of this rig are read and replayed and what is estimated from them
  /// (identify, identify validate). Absent: the scenario is no rig file.
  std::optional<IdentifySpec> identify;
};

/// Every rule a scenario must satisfy beyond each field's own bounds, including the rules its
/// parts' constructors check (the plant's model::validate, the D/A and sensor ranges, a whole
/// number of control periods, the random force's window inside the run, the controller's
/// control::validate at the scenario's period, ...). Keys are dotted TOML paths
/// ("plant.cylinder.stroke_m", "controller.tracking_time_constant_s"); empty: valid. The io
/// loader reports the first with its file:line.
[[nodiscard]] std::vector<FieldError> validate(const Scenario& scenario);

/// The plant `scenario`'s controllers are designed on: `design_plant` if stated, else `plant`.
[[nodiscard]] inline const model::PlantParameters& design_plant(const Scenario& scenario) noexcept {
  return scenario.design_plant ? *scenario.design_plant : scenario.plant;
}

}  // namespace hydrosteer::sim

// --- parameter tables (Describe<>): keys, units, bounds, docs; defaults are S{} --------------

namespace hydrosteer {

template <>
struct Describe<sim::MultiSineSpec> {
  using S = sim::MultiSineSpec;
  static constexpr std::string_view kind = "multisine";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(peak_amplitude_m, "m", {0.0, 10.0, true, false},
                       "Peak of the sum over the run (the components are scaled to reach it)."),
      HYDROSTEER_FIELD(min_frequency_Hz, "Hz", {0.0, 1.0e3, true, false},
                       "Lowest component frequency."),
      HYDROSTEER_FIELD(max_frequency_Hz, "Hz", {0.0, 1.0e3, true, false},
                       "Highest component frequency; must be >= min_frequency_Hz."),
      HYDROSTEER_FIELD(components, "1", 1, sim::kMaxMultiSineComponents,
                       "Number of sine components."),
      HYDROSTEER_FIELD(seed, "1", 0, sim::limits::kMaxSeed,
                       "Seed of the random amplitudes and phases."),
  };
};

template <>
struct Describe<sim::CsvReferenceSpec> {
  using S = sim::CsvReferenceSpec;
  static constexpr std::string_view kind = "csv";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(sample_period_s, "s", {0.0, 100.0, true, false},
                       "Spacing of the samples in the file (uniform grid from t = 0)."),
      HYDROSTEER_FIELD(path, TextRule::kNonEmpty,
                       "CSV file (relative paths are relative to the config file); first row is "
                       "the header."),
      HYDROSTEER_FIELD(column, TextRule::kNonEmpty, "Header name of the position column, in m."),
  };
};

template <>
struct Describe<sim::DisturbanceSpec> {
  using S = sim::DisturbanceSpec;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(on_s, "s", sim::limits::kTime,
                       "The force acts from this time on (omit: from the start). A constant force "
                       "with on_s is a step."),
      HYDROSTEER_FIELD(off_s, "s", sim::limits::kTime,
                       "The force stops at this time (omit: never); must exceed on_s."),
  };
};

template <>
struct Describe<sim::RandomForceSpec> {
  using S = sim::RandomForceSpec;
  static constexpr std::string_view kind = "random";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(amplitude_N, "N", {0.0, 1.0e7},
                       "Peak of the band-limited random force over its window (the paper: 1000 "
                       "N)."),
      HYDROSTEER_FIELD(min_frequency_Hz, "Hz", {0.0, 1.0e3, true, false},
                       "Lowest component frequency."),
      HYDROSTEER_FIELD(max_frequency_Hz, "Hz", {0.0, 1.0e3, true, false},
                       "Highest component frequency; must be >= min_frequency_Hz."),
      HYDROSTEER_FIELD(components, "1", 1, sim::kMaxRandomForceComponents,
                       "Number of sine components."),
      HYDROSTEER_FIELD(seed, "1", 0, sim::limits::kMaxSeed,
                       "Seed of the random frequencies and phases."),
  };
};

template <>
struct Describe<sim::CsvForceSpec> {
  using S = sim::CsvForceSpec;
  static constexpr std::string_view kind = "csv";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(sample_period_s, "s", {0.0, 100.0, true, false},
                       "Spacing of the samples in the file (uniform grid from t = 0)."),
      HYDROSTEER_FIELD(path, TextRule::kNonEmpty,
                       "CSV file (relative paths are relative to the config file); first row is "
                       "the header."),
      HYDROSTEER_FIELD(column, TextRule::kNonEmpty, "Header name of the force column, in N."),
  };
};

template <>
struct Describe<sim::Scenario> {
  using S = sim::Scenario;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(name, TextRule::kNonEmpty,
                       "Short name, written to the summary (default 'nominal')."),
      HYDROSTEER_FIELD(description, TextRule::kAny, "Free text: what the run is for."),
  };
};

}  // namespace hydrosteer
