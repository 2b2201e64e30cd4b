#pragma once
// Private to the io layer: which controller class runs a gains struct of the ControllerConfig
// variant, and how it is constructed. The loader needs nothing per controller (it reads the
// gains through Describe<>); running one needs this single mapping line.

#include <type_traits>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::io::detail {

/// ControllerOf<Gains>::type is the controller class; unspecialised: not runnable yet.
template <class Gains>
struct ControllerOf {};
template <>
struct ControllerOf<control::ProportionalGains> {
  using type = control::Proportional;
};
template <>
struct ControllerOf<control::PidGains> {
  using type = control::Pid;
};
template <>
struct ControllerOf<control::AbcGains> {
  using type = control::Abc;
};
template <>
struct ControllerOf<control::AbsmcDoGains> {
  using type = control::AbsmcDo;
};

template <class Gains>
inline constexpr bool kRunnable = requires { typename ControllerOf<Gains>::type; };

/// Constructs the controller with whichever of the conventional argument lists it takes:
/// (gains, nominal plant, control period), (gains, control period) or (gains).
template <class Gains>
[[nodiscard]] auto make_controller(const Gains& gains, const model::PlantParameters& nominal,
                                   double control_period_s) {
  using C = typename ControllerOf<Gains>::type;
  static_assert(control::ControllerLike<C>);
  if constexpr (std::is_constructible_v<C, const Gains&, const model::PlantParameters&, double>) {
    return C(gains, nominal, control_period_s);
  } else if constexpr (std::is_constructible_v<C, const Gains&, double>) {
    return C(gains, control_period_s);
  } else {
    return C(gains);
  }
}

}  // namespace hydrosteer::io::detail
