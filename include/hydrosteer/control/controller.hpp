#pragma once
/// \file
/// The controller concept. Any type that satisfies `ControllerLike` can be closed around the
/// plant by the simulator and, unchanged, run in the real-time loop.
///
/// Time is part of the contract: a controller is designed for one control period T_c (its
/// discretisation, filters and observers depend on it) and says which. The simulator (and the
/// real-time loop) refuse a controller whose period differs from their own.

#include <array>
#include <concepts>
#include <cstdint>
#include <string_view>

#include "hydrosteer/control/types.hpp"

namespace hydrosteer::control {

template <class C>
concept ControllerLike = requires(C controller, const C const_controller, const Measurement& m,
                                  const ReferenceSample& r) {
  { controller.update(m, r) } noexcept -> std::same_as<Command>;
  { controller.reset() } noexcept;
  /// The control period T_c, s, the controller was built for.
  { const_controller.control_period_s() } noexcept -> std::same_as<double>;
  /// Samples dropped (bad measurement, command held, estimators predicted) since reset().
  { const_controller.dropped_samples() } noexcept -> std::same_as<std::int64_t>;
  /// Names of the internal signals, fixed at compile time.
  { C::kSignalNames } -> std::convertible_to<std::array<std::string_view, C::kSignalNames.size()>>;
  /// Their values after the last update, in the same order.
  { const_controller.signals() } noexcept
      -> std::same_as<std::array<double, C::kSignalNames.size()>>;
};

}  // namespace hydrosteer::control
