#pragma once
/// \file
/// The simulator closed around whichever controller an AnyController holds (std::visit, so the
/// loop itself stays a direct, non-virtual call).

#include <variant>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::sim {

/// Runs `simulator` closed around whichever controller `controller` holds.
template <class Observer>
RunResult run_closed_loop(Simulator& simulator, control::AnyController& controller,
                          Observer& observer) {
  return std::visit([&](auto& c) { return simulator.run(c, observer); }, controller);
}

inline RunResult run_closed_loop(Simulator& simulator, control::AnyController& controller) {
  NullObserver none;
  return run_closed_loop(simulator, controller, none);
}

}  // namespace hydrosteer::sim
