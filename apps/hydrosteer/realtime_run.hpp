#pragma once
// `hydrosteer run`: everything between the parsed options and the backend. prepare_run
// resolves and validates the configuration (nothing is created on an input error);
// execute_run runs the session on whichever backend the caller built (sim here; hil and comedi
// plug in with their own backend type) and writes DIR/trace.csv, trace.mat, summary.json,
// rt_stats.json, rt_trace.csv and the raw log rt_log.bin.

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"  // sim::Assembly, AnyController, Simulator
#include "hydrosteer/io/runtime_config.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/rt/session.hpp"

namespace hydrosteer::cli {

struct RunRequest {
  std::string config;              ///< file, "-" (stdin) or built-in name; empty: "nominal"
  std::vector<io::ScenarioOverride> overrides;  ///< --set, applied in order
  std::filesystem::path out_dir = "out/run";
  std::string controller;          ///< empty: the scenario's
  std::string backend = "sim";
  double duration_s = -1.0;        ///< < 0: the scenario's duration; 0: until stopped
  std::filesystem::path socket;    ///< empty: no control socket
  std::vector<std::string> faults; ///< --fault options
  io::MatVersion mat_version = io::MatVersion::kV5;
  std::optional<int> fifo_priority;
  std::optional<int> cpu;
  bool lock_memory = false;
  std::string overrun_policy;      ///< empty: the config's
  // hil backend
  std::string connect;             ///< plant-server address, e.g. 127.0.0.1:47000
  std::filesystem::path key;       ///< pre-shared key file (hydrosteer keygen)
  std::string hil_mode = "free";   ///< lockstep | free
  double hil_reply_window = 0.5;   ///< control periods a tick waits for the plant (lockstep)
  // comedi backend
  std::filesystem::path rig;       ///< rig file (channels, ranges, calibration)
};

/// Everything resolved before a backend exists.
struct RunContext {
  RunRequest request;
  io::RuntimeConfig config;
  sim::Assembly assembly;  ///< the one scenario assembly (sim/assembly.hpp)
  control::AnyController controller;
  rt::SessionConfig session;
};

/// Throws io::InputError for any invalid input (nothing is created).
[[nodiscard]] RunContext prepare_run(const RunRequest& request);

/// The simulator `simulate` builds for this scenario (the sim backend's plant), from the
/// scenario's assembly. With `supply_fraction` < 1 the supply pressure is scaled (the
/// supply_loss fault's plant; same reference, disturbance and sensors).
[[nodiscard]] sim::Simulator build_simulator(const RunContext& context,
                                             double supply_fraction = 1.0);

/// After the loop: converts the log and writes the outputs; prints the summary. Returns the
/// exit code (0 ok, 1 records lost, the plant stopped or the run was interrupted, 2 outputs not
/// writable).
[[nodiscard]] int finish_run(const RunContext& context, const rt::SessionResult& session,
                             sim::RunStatus plant_status,
                             const std::optional<model::PlantState>& final_state);

/// Runs the session on `backend`. Never throws for a failed run (the exit code says it).
template <rt::HardwareInterface H>
int execute_run(RunContext& context, H& backend, sim::RunStatus (*plant_status)(const H&) = nullptr,
                std::optional<model::PlantState> (*final_state)(const H&) = nullptr) {
  rt::LoopControl control;
  rt::StopOnSignals signals(control);
  rt::SessionResult session = std::visit(
      [&](auto& controller) {
        return rt::run_session(backend, controller, context.assembly.reference(), context.session,
                               control);
      },
      context.controller);
  return finish_run(context, session,
                    plant_status ? plant_status(backend) : sim::RunStatus::kCompleted,
                    final_state ? final_state(backend) : std::nullopt);
}

/// `hydrosteer run --probe`: the bare clock_nanosleep probe at the scenario's period.
[[nodiscard]] int run_probe_command(const RunRequest& request);

}  // namespace hydrosteer::cli
