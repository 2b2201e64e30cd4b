#pragma once
// Shared pieces of the runtime's tests: the nominal rig as a simulator and a session
// configuration that logs into a fresh temporary directory.

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/rt/session.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::rt::testing {

/// The nominal scenario (paper rig, proportional controller, 20 mm 1 Hz sine) over `duration_s`.
inline sim::Scenario nominal_scenario(double duration_s) {
  sim::Scenario s;
  s.simulation.duration_s = duration_s;
  return s;
}

inline sim::Simulator make_simulator(const sim::Scenario& scenario, double supply_fraction = 1.0) {
  sim::Scenario copy = scenario;
  copy.plant.fluid.supply_pressure_Pa *= supply_fraction;
  return sim::Assembly(copy).simulator();
}

inline sim::Reference make_reference(const sim::Scenario& scenario) {
  return sim::Assembly(scenario).reference();
}

inline SupervisorPlant plant_of(const sim::Scenario& s) {
  return {s.plant.cylinder.stroke_m,
          s.plant.fluid.supply_pressure_Pa,
          {s.sensors.position.min_value, s.sensors.pressure1.min_value, s.sensors.pressure2.min_value},
          {s.sensors.position.max_value, s.sensors.pressure1.max_value, s.sensors.pressure2.max_value}};
}

/// A directory under the system temp dir, removed with its files on destruction.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("hydrosteer_rt_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A session over the scenario's duration with the stall check relaxed to 1 s, so the shared
/// machine's scheduling noise does not latch an overrun fault in tests about other faults.
inline SessionConfig session_for(const sim::Scenario& s, const std::filesystem::path& dir) {
  SessionConfig c;
  const double period = s.simulation.control_period_s;
  c.loop = {period, static_cast<std::int64_t>(std::llround(s.simulation.duration_s / period)),
            OverrunPolicy::kContinue};
  c.supervisor.max_stall_s = 1.0;
  c.plant = plant_of(s);
  c.log_file = dir / "rt_log.bin";
  c.header_json = "{}";
  return c;
}

}  // namespace hydrosteer::rt::testing
