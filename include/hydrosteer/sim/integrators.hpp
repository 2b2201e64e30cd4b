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

/// Classical RK4 (Butcher tableau c = 0, 1/2, 1/2, 1; b = 1/6, 1/3, 1/3, 1/6), written as its
/// parts so that rk4_step and a loop that takes the stages of several independent steps
/// together (Simulator::integrate_period, for one run or several) compute the same numbers with the same operations.
namespace rk4 {
/// Time of stage s (0-based) of a step of size h from t.
[[nodiscard]] inline double stage_time(double t, double h, int stage) noexcept {
  return stage == 0 ? t : (stage == 3 ? t + h : t + 0.5 * h);
}
/// The state stage s (1..3) is evaluated at, from the previous stage's slope.
template <class State>
[[nodiscard]] State stage_state(const State& x, double h, int stage, const State& previous_slope) noexcept {
  return State(x + (stage == 3 ? h : 0.5 * h) * previous_slope);
}
/// The step's result from the four slopes.
template <class State>
[[nodiscard]] State combine(const State& x, double h, const State& k1, const State& k2,
                            const State& k3, const State& k4) noexcept {
  return State(x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
}
}  // namespace rk4

/// One classical RK4 step of size h from (t, x) whose first slope k1 = f(t, x) the caller has
/// already (a step that also interpolates inside itself needs it: Simulator's sensor taps).
template <class State, class System>
[[nodiscard]] State rk4_step_from(const System& f, double t, const State& x, double h,
                                  const State& k1) noexcept {
  const State k2 = f(rk4::stage_time(t, h, 1), rk4::stage_state(x, h, 1, k1));
  const State k3 = f(rk4::stage_time(t, h, 2), rk4::stage_state(x, h, 2, k2));
  const State k4 = f(rk4::stage_time(t, h, 3), rk4::stage_state(x, h, 3, k3));
  return rk4::combine(x, h, k1, k2, k3, k4);
}

/// One classical RK4 step of size h from (t, x); fourth-order accurate.
template <class State, class System>
[[nodiscard]] State rk4_step(const System& f, double t, const State& x, double h) noexcept {
  return rk4_step_from(f, t, x, h, State(f(t, x)));
}

/// One explicit Euler step from its slope k1 = f(t, x).
template <class State>
[[nodiscard]] State euler_step_from(const State& x, double h, const State& k1) noexcept {
  return State(x + h * k1);
}

/// One explicit Euler step; first-order accurate.
template <class State, class System>
[[nodiscard]] State euler_step(const System& f, double t, const State& x, double h) noexcept {
  return State(x + h * f(t, x));
}

}  // namespace hydrosteer::sim
