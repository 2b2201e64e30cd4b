#pragma once
/// \file
/// Reference trajectories with analytic derivatives up to third order (the backstepping laws
/// need r, r', r'', r'''). Each kind is a small value type with a noexcept `evaluate(t)`;
/// `Reference` is a variant over them, so the loop makes no virtual call.

#include <cstdint>
#include <variant>
#include <vector>

#include "hydrosteer/control/types.hpp"

namespace hydrosteer::sim {

using control::ReferenceSample;

/// r(t) = offset + amplitude sin(2 pi f t + phase).
struct SineReference {
  double amplitude_m = 0.02;
  double frequency_Hz = 1.0;
  double phase_rad = 0.0;
  double offset_m = 0.0;
  [[nodiscard]] ReferenceSample evaluate(double t_s) const noexcept;
};

/// Sum of sines ("random sinusoid"): amplitudes and phases drawn once from a seeded generator
/// at construction, then scaled so that the peak over [0, horizon] is `peak_amplitude_m`.
struct MultiSineReference {
  struct Component {
    double amplitude_m;
    double frequency_Hz;
    double phase_rad;
  };
  std::vector<Component> components;  ///< filled by `make`, fixed afterwards
  double offset_m = 0.0;

  /// `count` components at frequencies spread over [min_frequency_Hz, max_frequency_Hz].
  [[nodiscard]] static MultiSineReference make(double peak_amplitude_m, double min_frequency_Hz,
                                               double max_frequency_Hz, int count,
                                               std::uint64_t seed, double horizon_s);
  [[nodiscard]] ReferenceSample evaluate(double t_s) const noexcept;
};

/// A step of `height_m` at `start_s`, smoothed by a critically damped third-order filter with
/// time constant `time_constant_s` (so r''' is finite): r = h (1 - e^{-τ}(1 + τ + τ²/2)).
struct SmoothStepReference {
  double height_m = 0.01;
  double start_s = 0.0;
  double time_constant_s = 0.02;
  double initial_m = 0.0;
  [[nodiscard]] ReferenceSample evaluate(double t_s) const noexcept;
};

/// r = initial + slope (t - start) for t >= start.
struct RampReference {
  double slope_m_per_s = 0.01;
  double start_s = 0.0;
  double initial_m = 0.0;
  [[nodiscard]] ReferenceSample evaluate(double t_s) const noexcept;
};

/// Sampled reference (e.g. from CSV): positions on a uniform time grid, interpolated by a
/// cubic Hermite spline with central-difference slopes; derivatives are those of the spline,
/// acceleration and jerk by central differences of the spline slope (stated in docs).
struct SampledReference {
  double start_s = 0.0;
  double sample_period_s = 1.0e-3;
  std::vector<double> positions_m;
  [[nodiscard]] ReferenceSample evaluate(double t_s) const noexcept;
};

using Reference = std::variant<SineReference, MultiSineReference, SmoothStepReference,
                               RampReference, SampledReference>;

[[nodiscard]] inline ReferenceSample evaluate(const Reference& reference, double t_s) noexcept {
  return std::visit([t_s](const auto& r) noexcept { return r.evaluate(t_s); }, reference);
}

}  // namespace hydrosteer::sim
