#pragma once
/// \file
/// Fixed-step explicit integrators for the plant between control instants.
/// `System` is any callable `rate = f(t, x)`; the state type is fixed-size, so a step allocates
/// nothing. The reference (variable-step, tight tolerance) integrator is behind
/// reference_integrator.hpp (CVODE: hydrosteer/cvode/cvode_integrator.hpp).

namespace hydrosteer::sim {

enum class PlantIntegrator {
  kRk4,    ///< classical fourth-order Runge-Kutta, fixed step (default, real-time capable)
  kEuler,  ///< explicit Euler, fixed step (first order; for convergence studies only)
  kCvode,  ///< SUNDIALS CVODE, BDF with tight tolerances: the accuracy reference
};

/// One classical RK4 step of size h from (t, x); fourth-order accurate.
template <class State, class System>
[[nodiscard]] State rk4_step(const System& f, double t, const State& x, double h) noexcept {
  const State k1 = f(t, x);
  const State k2 = f(t + 0.5 * h, State(x + (0.5 * h) * k1));
  const State k3 = f(t + 0.5 * h, State(x + (0.5 * h) * k2));
  const State k4 = f(t + h, State(x + h * k3));
  return State(x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
}

/// One explicit Euler step; first-order accurate.
template <class State, class System>
[[nodiscard]] State euler_step(const System& f, double t, const State& x, double h) noexcept {
  return State(x + h * f(t, x));
}

}  // namespace hydrosteer::sim
