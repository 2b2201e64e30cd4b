#pragma once
/// \file
/// A scenario: everything that defines one closed-loop (or open-loop) run, as data.
/// The io layer loads it from TOML (`io/config.hpp`) and builds the simulator from it; the
/// paper's experiments are scenarios too (built in, and shipped under scenarios/).

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <variant>

#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/model/parameters.hpp"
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
};

/// Reference read from a CSV file: one column of positions on a uniform grid.
struct CsvReferenceSpec {
  std::string path;
  std::string column = "position_m";
  double sample_period_s = 1.0e-3;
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
};

struct CsvForceSpec {
  std::string path;
  std::string column = "force_N";
  double sample_period_s = 1.0e-3;
};

struct DisturbanceSpec {
  std::variant<NoForce, ConstantForce, RandomForceSpec, CsvForceSpec> profile = NoForce{};
  double on_s = -std::numeric_limits<double>::infinity();
  double off_s = std::numeric_limits<double>::infinity();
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
};

/// The plant `scenario`'s controllers are designed on: `design_plant` if stated, else `plant`.
[[nodiscard]] inline const model::PlantParameters& design_plant(const Scenario& scenario) noexcept {
  return scenario.design_plant ? *scenario.design_plant : scenario.plant;
}

}  // namespace hydrosteer::sim
