#include "hydrosteer/sim/reference.hpp"

#include "hydrosteer/sim/scan_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>

namespace hydrosteer::sim {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

ReferenceSample sine_sample(double amplitude, double frequency_Hz, double phase, double t) noexcept {
  const double w = kTwoPi * frequency_Hz;
  const double angle = w * t + phase;
  const double s = std::sin(angle);
  const double c = std::cos(angle);
  return {amplitude * s, amplitude * w * c, -amplitude * w * w * s, -amplitude * w * w * w * c};
}
}  // namespace

ReferenceSample SineReference::evaluate(double t_s) const noexcept {
  ReferenceSample r = sine_sample(amplitude_m, frequency_Hz, phase_rad, t_s);
  r.position_m += offset_m;
  return r;
}

MultiSineReference MultiSineReference::make(double peak_amplitude_m, double min_frequency_Hz,
                                            double max_frequency_Hz, int count, std::uint64_t seed,
                                            double horizon_s) {
  if (count < 1 || count > kMaxMultiSineComponents) {
    throw std::invalid_argument("multi-sine count must be in [1, " +
                                std::to_string(kMaxMultiSineComponents) + "]");
  }
  if (!(min_frequency_Hz > 0.0) || !(max_frequency_Hz >= min_frequency_Hz)) {
    throw std::invalid_argument("multi-sine needs 0 < min_frequency_Hz <= max_frequency_Hz");
  }
  if (!(peak_amplitude_m > 0.0) || !(horizon_s > 0.0)) {
    throw std::invalid_argument("multi-sine needs peak_amplitude_m > 0 and horizon_s > 0");
  }
  std::mt19937_64 generator(seed);
  std::uniform_real_distribution<double> amplitude(0.5, 1.0);
  std::uniform_real_distribution<double> phase(0.0, kTwoPi);
  MultiSineReference reference;
  for (int i = 0; i < count; ++i) {
    const double f = count == 1 ? max_frequency_Hz
                                : min_frequency_Hz + (max_frequency_Hz - min_frequency_Hz) * i /
                                                         static_cast<double>(count - 1);
    const double a = amplitude(generator);
    reference.components.push_back({a, f, phase(generator)});
  }
  // Scale to the requested peak over the horizon, found on a fine grid.
  const ScanGrid grid = make_scan_grid(0.0, horizon_s, 1.0 / (400.0 * max_frequency_Hz));
  double peak = 0.0;
  for (std::int64_t k = 0; k <= grid.intervals; ++k) {
    peak = std::max(peak, std::abs(reference.evaluate(grid.time(k)).position_m));
  }
  for (auto& c : reference.components) c.amplitude_m *= peak_amplitude_m / peak;
  return reference;
}

ReferenceSample MultiSineReference::evaluate(double t_s) const noexcept {
  ReferenceSample sum{offset_m, 0.0, 0.0, 0.0};
  for (const auto& c : components) {
    const ReferenceSample r = sine_sample(c.amplitude_m, c.frequency_Hz, c.phase_rad, t_s);
    sum.position_m += r.position_m;
    sum.velocity_m_per_s += r.velocity_m_per_s;
    sum.acceleration_m_per_s2 += r.acceleration_m_per_s2;
    sum.jerk_m_per_s3 += r.jerk_m_per_s3;
  }
  return sum;
}

TabulatedReference::TabulatedReference(Reference reference, double control_period_s,
                                       std::int64_t periods, bool tabulate)
    : reference_(std::move(reference)), control_period_s_(control_period_s), periods_(periods) {
  if (!tabulate || !(control_period_s > 0.0) || periods < 0 ||
      periods >= kMaxTabulatedReferenceInstants) {
    return;
  }
  samples_.resize(static_cast<std::size_t>(periods) + 1);
  for (std::int64_t k = 0; k <= periods; ++k) {
    // The simulator's instant t_k = k * T_c, computed as Simulator::sample computes it.
    samples_[static_cast<std::size_t>(k)] =
        evaluate(reference_, static_cast<double>(k) * control_period_s);
  }
}

ReferenceSample SmoothStepReference::evaluate(double t_s) const noexcept {
  if (t_s <= start_s) return {initial_m, 0.0, 0.0, 0.0};
  const double T = time_constant_s;
  const double tau = (t_s - start_s) / T;
  const double e = std::exp(-tau);
  return {initial_m + height_m * (1.0 - e * (1.0 + tau + 0.5 * tau * tau)),
          height_m / T * e * 0.5 * tau * tau,
          height_m / (T * T) * e * (tau - 0.5 * tau * tau),
          height_m / (T * T * T) * e * (1.0 - 2.0 * tau + 0.5 * tau * tau)};
}

ReferenceSample RampReference::evaluate(double t_s) const noexcept {
  if (t_s <= start_s) return {initial_m, 0.0, 0.0, 0.0};
  return {initial_m + slope_m_per_s * (t_s - start_s), slope_m_per_s, 0.0, 0.0};
}

ReferenceSample SampledReference::evaluate(double t_s) const noexcept {
  const std::size_t n = positions_m.size();
  if (n == 0) return {};
  if (n == 1) return {positions_m[0], 0.0, 0.0, 0.0};
  const double h = sample_period_s;
  const double last_time = start_s + static_cast<double>(n - 1) * h;
  if (t_s <= start_s) return {positions_m.front(), 0.0, 0.0, 0.0};
  if (t_s >= last_time) return {positions_m.back(), 0.0, 0.0, 0.0};
  const double u = (t_s - start_s) / h;
  std::size_t i = static_cast<std::size_t>(u);
  if (i >= n - 1) i = n - 2;
  const double s = u - static_cast<double>(i);
  const auto at = [&](std::ptrdiff_t j) {
    j = std::clamp<std::ptrdiff_t>(j, 0, static_cast<std::ptrdiff_t>(n) - 1);
    return positions_m[static_cast<std::size_t>(j)];
  };
  const auto ii = static_cast<std::ptrdiff_t>(i);
  const double p0 = at(ii);
  const double p1 = at(ii + 1);
  // Catmull-Rom slopes (central differences), per unit of s.
  const double m0 = 0.5 * (p1 - at(ii - 1));
  const double m1 = 0.5 * (at(ii + 2) - p0);
  // Cubic Hermite: p(s) = a s^3 + b s^2 + c s + d.
  const double a = 2.0 * p0 - 2.0 * p1 + m0 + m1;
  const double b = -3.0 * p0 + 3.0 * p1 - 2.0 * m0 - m1;
  const double c = m0;
  return {((a * s + b) * s + c) * s + p0, (3.0 * a * s * s + 2.0 * b * s + c) / h,
          (6.0 * a * s + 2.0 * b) / (h * h), 6.0 * a / (h * h * h)};
}

}  // namespace hydrosteer::sim
