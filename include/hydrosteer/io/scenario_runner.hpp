#pragma once
/// \file
/// Turns a validated scenario into a run: builds the plant, the reference and the disturbance
/// (reading CSV profiles), the controller named by the scenario (or the open-loop voltage
/// profile), runs the simulator and records the trace. Building may throw io::InputError (a
/// CSV that cannot be read, gains a controller rejects); the run itself never throws and
/// reports divergence through its status.

#include <string>

#include "hydrosteer/sim/disturbance.hpp"
#include "hydrosteer/sim/reference.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"
#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::io {

struct RunOutcome {
  sim::RunResult result;
  sim::TraceRecorder trace;
  std::string controller_name;  ///< a controller's type name, or "open_loop"
  std::string message;          ///< one line: how the run ended (time and state if it failed)
};

/// The reference of a spec: a multi-sine is drawn over [0, horizon_s]; CSV samples are read.
[[nodiscard]] sim::Reference build_reference(const sim::ReferenceSpec& spec, double horizon_s);

/// The disturbance of a spec; a random force is scaled over its window within [0, horizon_s].
[[nodiscard]] sim::Disturbance build_disturbance(const sim::DisturbanceSpec& spec,
                                                 double horizon_s);

/// Builds everything and runs the scenario once (closed loop, or open loop if it says so).
[[nodiscard]] RunOutcome run_scenario(const sim::Scenario& scenario);

}  // namespace hydrosteer::io
