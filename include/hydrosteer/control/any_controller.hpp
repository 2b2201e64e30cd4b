#pragma once
/// \file
/// One value type for "whichever controller the config chose", so the CLI and the experiments
/// need not care: `make_controller` is the configure step (validates, may allocate, throws
/// std::invalid_argument). The simulator runs the chosen alternative with `run_closed_loop`
/// (sim/closed_loop.hpp: the sim layer knows controllers, never the other way round).

#include <span>
#include <string_view>
#include <variant>
#include <vector>

#include "hydrosteer/control/abc.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {

/// The controllers, alternative i being the law of ControllerConfig's alternative i.
using AnyController = std::variant<Proportional, Pid, Abc, AbsmcDo, ArcLeso>;

/// Builds the controller for `config`; the model-based laws use `nominal` as their design
/// model (the plant the controller believes in, not necessarily the simulated one).
[[nodiscard]] AnyController make_controller(const ControllerConfig& config,
                                            const model::PlantParameters& nominal,
                                            double control_period_s,
                                            const MeasurementRange& range = {});

/// Every rule `config`'s gains must satisfy at control period T_c, as its controller's
/// constructor checks them (table bounds and the cross-field rules of PID and ABC). Keys are
/// the gains' own keys; empty: valid.
[[nodiscard]] std::vector<FieldError> validate(const ControllerConfig& config,
                                               double control_period_s);

/// Names of the chosen controller's internal signals (static storage).
[[nodiscard]] std::span<const std::string_view> signal_names(const AnyController& controller) noexcept;

/// The `type` of the chosen controller: controller_type_names()[its alternative].
[[nodiscard]] std::string_view type_name(const AnyController& controller) noexcept;

}  // namespace hydrosteer::control
