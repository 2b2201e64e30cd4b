#pragma once
/// \file
/// A synthesised cutting-load record standing in for the paper's ground-test data (Section
/// 4.2.4: "relevant experimental data ... applied to the experimental prototype"). The paper
/// does not publish that record, so hydrosteer generates a documented, seeded substitute with
/// the three features a coal auger's cutting force shows:
///   - a slow drift (coal seam hardness changing as the auger advances): a mean force plus a
///     low-frequency sine;
///   - harmonics of the auger's rotation (the cutting picks engage periodically): a fundamental
///     at the rotation frequency and its first overtones;
///   - random bursts (hard inclusions, gangue): raised-cosine pulses with Poisson arrival
///     times and uniformly drawn heights.
/// The record is sampled on a uniform grid (a sim::SampledForce, linearly interpolated by the
/// simulator). Random numbers come from std::mt19937_64 turned into uniforms by bit
/// manipulation (not std::uniform_real_distribution, whose algorithm differs between standard
/// libraries), so the record is the same on every platform for a given seed.

#include <array>
#include <cstdint>

#include "hydrosteer/sim/disturbance.hpp"

namespace hydrosteer::analysis {

struct CuttingLoadSpec {
  double duration_s = 6.0;
  double sample_period_s = 1.0e-3;
  double mean_force_N = 300.0;          ///< average cutting resistance along the cylinder
  double drift_amplitude_N = 250.0;     ///< slow change of seam hardness
  double drift_frequency_Hz = 0.15;
  double rotation_frequency_Hz = 1.6;   ///< auger speed, about 100 rpm
  std::array<double, 3> harmonic_amplitudes_N{200.0, 100.0, 50.0};  ///< 1x, 2x, 3x rotation
  double burst_rate_per_s = 1.5;        ///< mean arrivals of hard inclusions
  double burst_min_N = 200.0;
  double burst_max_N = 600.0;
  double burst_duration_s = 0.08;       ///< raised-cosine pulse length
  std::uint64_t seed = 2021;
};

/// The force record on [0, duration] (duration / sample_period + 1 samples). Throws
/// std::invalid_argument for a non-positive duration, period or rate, or burst_max < burst_min.
[[nodiscard]] sim::SampledForce synthesise_cutting_load(const CuttingLoadSpec& spec = {});

}  // namespace hydrosteer::analysis
