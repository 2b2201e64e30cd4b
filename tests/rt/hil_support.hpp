#pragma once
// Shared by the HIL tests: the paper's nominal scenario, a plant server in a thread on
// 127.0.0.1 (bounded: stopped by its destructor), backend options for a scenario.
#include "hydrosteer/rt/hil_backend.hpp"

#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "../io/io_test_support.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/rt/plant_server.hpp"
#include "hydrosteer/sim/trace.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::rt::testing {

inline 
/// The paper's nominal scenario (4.2.1) with ABSMC-DO, shortened to `duration_s` (> 0).
sim::Scenario paper_nominal_scenario(double duration_s = 0.0) {
  sim::Scenario s = io::load_scenario(hydrosteer::testing::source_dir() / "scenarios" /
                                      "paper_4_2_1_no_disturbance.toml");
  if (duration_s > 0.0) s.simulation.duration_s = duration_s;
  return s;
}

inline sim::Simulator make_plant(const sim::Scenario& s) { return make_plant_simulator(s); }

/// A plant server serving on 127.0.0.1:<free port> in a thread until the fixture ends.
class ServedPlant {
 public:
  ServedPlant(const sim::Scenario& scenario, const PreSharedKey& key, LinkFaultSpec faults = {})
      : simulator_(make_plant(scenario)),
        server_(simulator_, key, PlantServerOptions{parse_endpoint("127.0.0.1:0"), 1.0, 0, faults}),
        thread_([this] { server_.serve(stop_); }) {}
  ~ServedPlant() { stop(); }
  [[nodiscard]] UdpEndpoint endpoint() const { return server_.local_endpoint(); }
  /// Read only after the thread stopped (stop()).
  [[nodiscard]] const PlantServer& server() const { return server_; }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  sim::Simulator simulator_;
  PlantServer server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

inline HilBackendOptions options_for(const sim::Scenario& s, const UdpEndpoint& plant, HilMode mode) {
  HilBackendOptions o;
  o.plant = plant;
  o.mode = mode;
  o.control_period_s = s.simulation.control_period_s;
  o.period_count = std::llround(s.simulation.duration_s / s.simulation.control_period_s);
  return o;
}

inline control::AbsmcDo make_controller(const sim::Scenario& s) {
  return std::get<control::AbsmcDo>(analysis::make_experiment(s).controller());
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace hydrosteer::rt::testing
