#pragma once
/// \file
/// Reference trajectories with analytic derivatives up to third order (the backstepping laws
/// need r, r', r'', r'''). Each kind is a small value type with a noexcept `evaluate(t)`;
/// `Reference` is a variant over them, so the loop makes no virtual call.

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/parameter_limits.hpp"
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
  bool operator==(const SineReference&) const = default;
};

/// Most components a multi-sine takes (its Describe<> row and `make` share it).
inline constexpr int kMaxMultiSineComponents = 64;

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
  bool operator==(const SmoothStepReference&) const = default;
};

/// r = initial + slope (t - start) for t >= start.
struct RampReference {
  double slope_m_per_s = 0.01;
  double start_s = 0.0;
  double initial_m = 0.0;
  [[nodiscard]] ReferenceSample evaluate(double t_s) const noexcept;
  bool operator==(const RampReference&) const = default;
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

/// Most control instants a TabulatedReference stores (32 B each: 4 MiB, 131 s at 1 kHz); a
/// longer run evaluates its reference at every tick instead (same values).
inline constexpr std::int64_t kMaxTabulatedReferenceInstants = std::int64_t{1} << 17;

/// A reference with its samples r(t_k), k = 0..periods, at the control instants
/// t_k = k * control_period_s, evaluated once at construction: what does not vary between the
/// runs of one assembly (sim::Assembly builds one and every simulator it builds shares it,
/// read-only, across threads). `at(k)` returns the stored sample, which is bit-identical to
/// `evaluate(reference(), k * control_period_s)` (the same call, made earlier); outside the
/// table, or untabulated (`tabulate` false, or more than kMaxTabulatedReferenceInstants
/// instants), it evaluates. Immutable after construction.
class TabulatedReference {
 public:
  TabulatedReference(Reference reference, double control_period_s, std::int64_t periods,
                     bool tabulate = true);

  [[nodiscard]] const Reference& reference() const noexcept { return reference_; }
  [[nodiscard]] double control_period_s() const noexcept { return control_period_s_; }
  [[nodiscard]] std::int64_t periods() const noexcept { return periods_; }
  [[nodiscard]] bool tabulated() const noexcept { return !samples_.empty(); }

  /// r at t_k = k * control_period_s (no allocation, no throw).
  [[nodiscard]] ReferenceSample at(std::int64_t k) const noexcept {
    if (k >= 0 && static_cast<std::uint64_t>(k) < samples_.size()) {
      return samples_[static_cast<std::size_t>(k)];
    }
    return evaluate(reference_, static_cast<double>(k) * control_period_s_);
  }

 private:
  Reference reference_;
  double control_period_s_;
  std::int64_t periods_;
  std::vector<ReferenceSample> samples_;
};

}  // namespace hydrosteer::sim

// --- parameter tables (Describe<>): keys, units, bounds, docs; defaults are S{} --------------

namespace hydrosteer {

template <>
struct Describe<sim::SineReference> {
  using S = sim::SineReference;
  static constexpr std::string_view kind = "sine";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(amplitude_m, "m", sim::limits::kLength,
                       "Amplitude of r = offset + amplitude sin(2 pi f t + phase)."),
      HYDROSTEER_FIELD(frequency_Hz, "Hz", {0.0, 1.0e3}, "Frequency f."),
      HYDROSTEER_FIELD(phase_rad, "rad", {-100.0, 100.0}, "Phase at t = 0."),
      HYDROSTEER_FIELD(offset_m, "m", sim::limits::kLength, "Constant offset."),
  };
};

template <>
struct Describe<sim::SmoothStepReference> {
  using S = sim::SmoothStepReference;
  static constexpr std::string_view kind = "smooth_step";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(height_m, "m", sim::limits::kLength, "Step height h."),
      HYDROSTEER_FIELD(start_s, "s", sim::limits::kTime, "Time of the step."),
      HYDROSTEER_FIELD(time_constant_s, "s", {0.0, 100.0, true, false},
                       "Time constant of the critically damped third-order smoothing filter."),
      HYDROSTEER_FIELD(initial_m, "m", sim::limits::kLength, "Position before the step."),
  };
};

template <>
struct Describe<sim::RampReference> {
  using S = sim::RampReference;
  static constexpr std::string_view kind = "ramp";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(slope_m_per_s, "m/s", {-10.0, 10.0}, "Ramp slope."),
      HYDROSTEER_FIELD(start_s, "s", sim::limits::kTime, "Time the ramp starts."),
      HYDROSTEER_FIELD(initial_m, "m", sim::limits::kLength, "Position before the ramp."),
  };
};

}  // namespace hydrosteer
