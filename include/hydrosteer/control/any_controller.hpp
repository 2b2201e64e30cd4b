#pragma once
/// \file
/// One value type for "whichever controller the config chose", so the CLI and the experiments
/// need not care: `make_controller` is the configure step (validates, may allocate, throws
/// std::invalid_argument); `run_closed_loop` runs the simulator with the chosen alternative
/// (std::visit, so the loop itself stays a direct, non-virtual call).

#include <span>
#include <string_view>
#include <variant>

#include "hydrosteer/control/abc.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/parameters.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::control {

using AnyController = std::variant<Proportional, Pid, Abc, AbsmcDo>;

/// Builds the controller for `config`; the model-based laws use `nominal` as their design
/// model (the plant the controller believes in, not necessarily the simulated one).
[[nodiscard]] AnyController make_controller(const ControllerConfig& config,
                                            const model::PlantParameters& nominal,
                                            double control_period_s,
                                            const MeasurementRange& range = {});

/// Names of the chosen controller's internal signals (static storage).
[[nodiscard]] std::span<const std::string_view> signal_names(const AnyController& controller) noexcept;

/// `kTypeName` of the chosen controller's gains ("proportional", "pid", "abc", "absmc-do").
[[nodiscard]] std::string_view type_name(const AnyController& controller) noexcept;

/// Runs `simulator` closed around whichever controller `controller` holds.
template <class Observer>
sim::RunResult run_closed_loop(sim::Simulator& simulator, AnyController& controller,
                               Observer& observer) {
  return std::visit([&](auto& c) { return simulator.run(c, observer); }, controller);
}

inline sim::RunResult run_closed_loop(sim::Simulator& simulator, AnyController& controller) {
  sim::NullObserver none;
  return run_closed_loop(simulator, controller, none);
}

}  // namespace hydrosteer::control
