#include "hydrosteer/sim/disturbance.hpp"

#include "hydrosteer/sim/scan_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace hydrosteer::sim {

RandomForce RandomForce::make(double amplitude_N, double min_frequency_Hz, double max_frequency_Hz,
                              int count, std::uint64_t seed, double window_start_s,
                              double window_end_s) {
  if (count < 1 || count > kMaxRandomForceComponents) {
    throw std::invalid_argument("random force count must be in [1, " +
                                std::to_string(kMaxRandomForceComponents) + "]");
  }
  if (!(min_frequency_Hz > 0.0) || !(max_frequency_Hz >= min_frequency_Hz)) {
    throw std::invalid_argument("random force needs 0 < min_frequency_Hz <= max_frequency_Hz");
  }
  if (!(amplitude_N >= 0.0)) throw std::invalid_argument("random force amplitude_N must be >= 0");
  if (!(window_end_s > window_start_s)) throw std::invalid_argument("random force window is empty");
  std::mt19937_64 generator(seed);
  std::uniform_real_distribution<double> frequency(min_frequency_Hz, max_frequency_Hz);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  std::uniform_real_distribution<double> weight(0.5, 1.0);
  RandomForce force;
  for (int i = 0; i < count; ++i) {
    const double f = frequency(generator);
    const double p = phase(generator);
    force.components.push_back({weight(generator), f, p});
  }
  const ScanGrid grid =
      make_scan_grid(window_start_s, window_end_s, 1.0 / (400.0 * max_frequency_Hz));
  double peak = 0.0;
  for (std::int64_t k = 0; k <= grid.intervals; ++k) {
    peak = std::max(peak, std::abs(force.evaluate(grid.time(k)).force_N));
  }
  for (auto& c : force.components) c.amplitude_N *= peak > 0.0 ? amplitude_N / peak : 0.0;
  return force;
}

ForceSample RandomForce::evaluate(double t_s) const noexcept {
  ForceSample sum;
  for (const auto& c : components) {
    const double w = 2.0 * std::numbers::pi * c.frequency_Hz;
    const double angle = w * t_s + c.phase_rad;
    sum.force_N += c.amplitude_N * std::sin(angle);
    sum.rate_N_per_s += c.amplitude_N * w * std::cos(angle);
  }
  return sum;
}

ForceSample SampledForce::evaluate(double t_s) const noexcept {
  const std::size_t n = forces_N.size();
  if (n == 0) return {};
  const double u = (t_s - start_s) / sample_period_s;
  if (n == 1 || u <= 0.0) return {forces_N.front(), 0.0};
  if (u >= static_cast<double>(n - 1)) return {forces_N.back(), 0.0};
  const auto i = static_cast<std::size_t>(u);
  const double s = u - static_cast<double>(i);
  const double slope = (forces_N[i + 1] - forces_N[i]) / sample_period_s;
  return {forces_N[i] + s * (forces_N[i + 1] - forces_N[i]), slope};
}

}  // namespace hydrosteer::sim
