#include "hydrosteer/analysis/cutting_load.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace hydrosteer::analysis {
namespace {

/// Uniform in [0, 1) from the top 53 bits of one draw: portable across standard libraries.
double unit_uniform(std::mt19937_64& generator) {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return static_cast<double>(generator() >> 11) * kTwoToMinus53;
}

}  // namespace

sim::SampledForce synthesise_cutting_load(const CuttingLoadSpec& spec) {
  if (!(spec.duration_s > 0.0) || !(spec.sample_period_s > 0.0) ||
      !(spec.burst_rate_per_s >= 0.0) || !(spec.burst_duration_s > 0.0) ||
      !(spec.burst_max_N >= spec.burst_min_N)) {
    throw std::invalid_argument(
        "cutting load needs duration_s > 0, sample_period_s > 0, burst_rate_per_s >= 0, "
        "burst_duration_s > 0 and burst_max_N >= burst_min_N");
  }
  const auto samples =
      static_cast<std::size_t>(std::llround(spec.duration_s / spec.sample_period_s)) + 1;
  std::mt19937_64 generator(spec.seed);
  // Burst arrival times: exponential gaps (Poisson process), heights uniform.
  struct Burst {
    double start_s;
    double height_N;
  };
  std::vector<Burst> bursts;
  if (spec.burst_rate_per_s > 0.0) {
    double arrival = 0.0;
    for (;;) {
      arrival += -std::log(1.0 - unit_uniform(generator)) / spec.burst_rate_per_s;
      if (arrival >= spec.duration_s) break;
      const double height =
          spec.burst_min_N + (spec.burst_max_N - spec.burst_min_N) * unit_uniform(generator);
      bursts.push_back({arrival, height});
    }
  }
  std::array<double, 3> harmonic_phase{};
  for (double& phase : harmonic_phase) phase = 2.0 * std::numbers::pi * unit_uniform(generator);
  const double drift_phase = 2.0 * std::numbers::pi * unit_uniform(generator);

  sim::SampledForce force;
  force.start_s = 0.0;
  force.sample_period_s = spec.sample_period_s;
  force.forces_N.resize(samples);
  for (std::size_t i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) * spec.sample_period_s;  // t_i = i T, no sum
    double f = spec.mean_force_N +
               spec.drift_amplitude_N *
                   std::sin(2.0 * std::numbers::pi * spec.drift_frequency_Hz * t + drift_phase);
    for (std::size_t h = 0; h < harmonic_phase.size(); ++h) {
      const double order = static_cast<double>(h + 1);
      f += spec.harmonic_amplitudes_N[h] *
           std::sin(2.0 * std::numbers::pi * order * spec.rotation_frequency_Hz * t +
                    harmonic_phase[h]);
    }
    for (const Burst& b : bursts) {
      const double tau = (t - b.start_s) / spec.burst_duration_s;
      if (tau >= 0.0 && tau <= 1.0) {
        f += b.height_N * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * tau));
      }
    }
    force.forces_N[i] = f;
  }
  return force;
}

}  // namespace hydrosteer::analysis
