#pragma once
/// \file
/// A controller's internal state as a flat vector, for the sampled-loop analysis
/// (analysis/sampled_loop.hpp), which linearises the one-control-period map of the closed loop
/// -- plant, sensor delay line, D/A hold and controller together -- by central finite
/// differences on that vector. It needs to read the controller's memory at an operating point,
/// perturb it and put it back, so a controller that wants to be analysed exposes:
///
///   static constexpr std::size_t kStateSize;             // number of entries, fixed at compile time
///   std::array<double, kStateSize> state() const noexcept;
///   void set_state(const std::array<double, kStateSize>& x) noexcept;
///
/// The contract (what the analysis relies on; tests/control/controller_state_test.cpp checks it
/// for every controller that has it):
///   - state() holds EVERYTHING a good sample's update(m, r) reads besides m, r and the gains:
///     after `c2.set_state(c1.state())` both give bit-identical commands and states for the
///     same (m, r). Observer and estimator states (kinematic observer p, v, b; the ESO's z1, z2;
///     a filtered velocity; an integrator; adaptive estimates) belong in it.
///   - set_state() leaves the controller as after a good update ("primed"): the first-sample
///     initialisations (an ESO's z1 = s, a differentiator's z0 = y) must not run afterwards.
///   - Entries in SI units, each named in the controller's header next to kStateSize. Entries a
///     configuration does not use (the differentiator's in observer mode) may stay in the
///     vector: update() neither reads nor writes them, and the analysis detects and drops such
///     inert coordinates (they would otherwise give an eigenvalue of exactly 1).
///   - Memory that only a dropped sample reads (the last command held through it) need not be
///     in it: the analysis linearises the loop with good samples.
///   - Both are noexcept and allocate nothing (they are not on the real-time path, but cheap).
///
/// Discontinuous terms. A finite difference across a jump (ABSMC-DO's exact eps sgn(s), eq. 19)
/// is meaningless, so a controller with such a term also offers
///
///   bool hold_switching(bool hold) noexcept;
///
/// hold_switching(true) freezes every discontinuous term at the value it had in the last update
/// before the call (the operating point's value), so update() is then the continuous rest of the
/// law; hold_switching(false) releases it. It returns true when the controller has a
/// discontinuous term in its current configuration (exact sign, eps > 0), false when there is
/// nothing to hold (a boundary-layer sign is continuous and is linearised as it is). The
/// analysis says in its output which terms it held; the held term's effect is bounded
/// separately (the ultimate bound of analysis/gain_certificate.hpp, eps against |D - z2|).
/// Kinks (saturation, g_n(sgn u), whose u = N/g_n(sgn N) is continuous at N = 0) need no hold.
///
/// A new controller becomes analysable by implementing the three members above and adding its
/// alternative to analysis::sampled_loop_analysis (one line in src/analysis/gain_certificate.cpp).

#include <array>
#include <concepts>
#include <cstddef>

#include "hydrosteer/control/controller.hpp"

namespace hydrosteer::control {

template <class C>
concept ControllerWithState =
    ControllerLike<C> && requires(C controller, const C const_controller,
                                  const std::array<double, C::kStateSize>& x) {
      { C::kStateSize } -> std::convertible_to<std::size_t>;
      { const_controller.state() } noexcept -> std::same_as<std::array<double, C::kStateSize>>;
      { controller.set_state(x) } noexcept;
    };

/// A controller with a discontinuous term it can hold (see above).
template <class C>
concept SwitchingHoldable = requires(C controller, bool hold) {
  { controller.hold_switching(hold) } noexcept -> std::same_as<bool>;
};

}  // namespace hydrosteer::control
