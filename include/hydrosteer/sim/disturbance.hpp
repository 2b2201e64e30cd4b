#pragma once
/// \file
/// External load force F_L(t) on the piston, with its time derivative (the design model's
/// disturbance term d uses F_L'). Every kind can be windowed: applied only on [on_s, off_s).

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/parameter_limits.hpp"
#include <cstdint>
#include <limits>
#include <variant>
#include <vector>

namespace hydrosteer::sim {

struct ForceSample {
  double force_N = 0.0;
  double rate_N_per_s = 0.0;
};

struct NoForce {
  [[nodiscard]] ForceSample evaluate(double) const noexcept { return {}; }
  bool operator==(const NoForce&) const = default;
};

struct ConstantForce {
  double force_N = 0.0;
  [[nodiscard]] ForceSample evaluate(double) const noexcept { return {force_N, 0.0}; }
  bool operator==(const ConstantForce&) const = default;
};

/// Most components a random force takes (its Describe<> row and `make` share it).
inline constexpr int kMaxRandomForceComponents = 256;

/// Band-limited random force: a sum of sines with seeded random frequencies (uniform in
/// [min, max] Hz) and phases, scaled so that its peak over the window is `amplitude_N`.
struct RandomForce {
  struct Component {
    double amplitude_N;
    double frequency_Hz;
    double phase_rad;
  };
  std::vector<Component> components;
  [[nodiscard]] static RandomForce make(double amplitude_N, double min_frequency_Hz,
                                        double max_frequency_Hz, int count, std::uint64_t seed,
                                        double window_start_s, double window_end_s);
  [[nodiscard]] ForceSample evaluate(double t_s) const noexcept;
};

/// Force sampled on a uniform grid (e.g. from CSV), linearly interpolated; the rate is the
/// slope of the segment.
struct SampledForce {
  double start_s = 0.0;
  double sample_period_s = 1.0e-3;
  std::vector<double> forces_N;
  [[nodiscard]] ForceSample evaluate(double t_s) const noexcept;
};

using ForceProfile = std::variant<NoForce, ConstantForce, RandomForce, SampledForce>;

/// A force profile switched on at `on_s` and off at `off_s` (a step when the profile is
/// constant). The rate ignores the switching instants' impulses (they are steps in F_L).
struct Disturbance {
  ForceProfile profile = NoForce{};
  double on_s = -std::numeric_limits<double>::infinity();
  double off_s = std::numeric_limits<double>::infinity();

  /// F_L(t), right-continuous at the switching instants: on at on_s, off at off_s.
  [[nodiscard]] ForceSample evaluate(double t_s) const noexcept {
    if (t_s < on_s || t_s >= off_s) return {};
    return std::visit([t_s](const auto& p) noexcept { return p.evaluate(t_s); }, profile);
  }

  /// The left limit F_L(t-): off at on_s, still on at off_s. An integration step [t0, t1] that
  /// ends on a switching instant must see the force as it was inside the step, so the
  /// integrators evaluate stages after t0 with this (see Simulator::advance_plant).
  [[nodiscard]] ForceSample evaluate_left(double t_s) const noexcept {
    if (t_s <= on_s || t_s > off_s) return {};
    return std::visit([t_s](const auto& p) noexcept { return p.evaluate(t_s); }, profile);
  }

  /// The force an integrator stage at `t_s` sees inside a step that starts at `step_start_s`.
  [[nodiscard]] ForceSample evaluate_in_step(double t_s, double step_start_s) const noexcept {
    return t_s > step_start_s ? evaluate_left(t_s) : evaluate(t_s);
  }
};

}  // namespace hydrosteer::sim

// --- parameter tables (Describe<>): keys, units, bounds, docs; defaults are S{} --------------

namespace hydrosteer {

template <>
struct Describe<sim::NoForce> {
  using S = sim::NoForce;
  static constexpr std::string_view kind = "none";
  static constexpr auto fields = std::tuple{};
};

template <>
struct Describe<sim::ConstantForce> {
  using S = sim::ConstantForce;
  static constexpr std::string_view kind = "constant";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(force_N, "N", {-1.0e7, 1.0e7},
                       "External load force F_L, opposing positive motion."),
  };
};

}  // namespace hydrosteer
