#pragma once
/// \file
/// Frequency response from measured data (a rig log): the H1 estimator with Welch's averaging,
/// and the coherence that says where to believe it.
///
/// The record (input u_n, output y_n, sample period T) is cut into segments of L samples that
/// overlap by `overlap` (0.5: half); each is detrended (its least-squares line removed: a
/// drifting position would otherwise leak into every bin), Hann-windowed and transformed (FFTW,
/// private to the analysis layer). With U_s, Y_s the segments' transforms,
///     S_uu = sum_s |U_s|^2,   S_yy = sum_s |Y_s|^2,   S_uy = sum_s conj(U_s) Y_s,
///     H1 = S_uy / S_uu,       coherence gamma^2 = |S_uy|^2 / (S_uu S_yy)   (in [0, 1]),
/// at f_k = k / (L T), k = 1 .. L/2. H1 is unbiased by output noise (noise uncorrelated with the
/// input averages out of S_uy); input noise biases it low, and a closed loop's feedback of the
/// output noise into the input biases it too, which the coherence shows. gamma^2 near 1: the
/// output is linear in the input there; low: noise, nonlinearity or no excitation.
/// A bin counts as `excited` when its input power is at least excited_fraction of the largest
/// (a multisine excites only its lines; between them H1 is noise).

#include <complex>
#include <span>
#include <string>
#include <vector>

#include "hydrosteer/analysis/frequency_response.hpp"

namespace hydrosteer::analysis {

struct SpectralSettings {
  /// Segment length L, a power of two; 0: the largest power of two with at least 8 segments
  /// (at half overlap) and at least 256 samples.
  int segment_samples = 0;
  double overlap = 0.5;             ///< fraction of a segment shared with the next, [0, 0.9]
  /// Input power, relative to the largest bin's, that counts as excited: 1e-6 (60 dB down)
  /// keeps rig A's small 17 and 41 Hz lines and drops the window's leakage between lines.
  double excited_fraction = 1e-6;
  bool excited_only = true;         ///< keep the excited bins only (the others are noise)
  double from_Hz = 0.0;             ///< bins kept: [from_Hz, to_Hz] (to_Hz 0: the Nyquist)
  double to_Hz = 0.0;
};

struct SpectralEstimate {
  double sample_period_s = 0.0;
  int segment_samples = 0;
  int segments = 0;
  double resolution_Hz = 0.0;
  /// One point per bin (per excited bin with excited_only): response (H1), coherence;
  /// distortion NaN; settled = excited.
  std::vector<ResponsePoint> points;
};

/// H1 and coherence of `output` per `input` sampled every `sample_period_s`. Throws
/// std::invalid_argument for records of different lengths, fewer than 2 segments of 256
/// samples, a non-finite sample or settings outside their ranges.
[[nodiscard]] SpectralEstimate estimate_h1(std::span<const double> input,
                                           std::span<const double> output,
                                           double sample_period_s,
                                           const SpectralSettings& settings = {});

/// The sample period of a time column that steps uniformly (to a relative 1e-6 of the mean
/// step); throws std::invalid_argument naming the first row that does not, as `row` + its index.
[[nodiscard]] double uniform_sample_period(std::span<const double> time_s);

}  // namespace hydrosteer::analysis
