#pragma once
/// \file
/// The controller concept. Any type that satisfies `ControllerLike` can be closed around the
/// plant by the simulator and, unchanged, run in the real-time loop.

#include <array>
#include <concepts>
#include <string_view>

#include "hydrosteer/control/types.hpp"

namespace hydrosteer::control {

template <class C>
concept ControllerLike = requires(C controller, const C const_controller, const Measurement& m,
                                  const ReferenceSample& r) {
  { controller.update(m, r) } noexcept -> std::same_as<Command>;
  { controller.reset() } noexcept;
  /// Names of the internal signals, fixed at compile time.
  { C::kSignalNames } -> std::convertible_to<std::array<std::string_view, C::kSignalNames.size()>>;
  /// Their values after the last update, in the same order.
  { const_controller.signals() } noexcept
      -> std::same_as<std::array<double, C::kSignalNames.size()>>;
};

}  // namespace hydrosteer::control
