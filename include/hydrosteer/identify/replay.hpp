#pragma once
/// \file
/// A log's experiment replayed on a model, and how well the model reproduces the log
/// (docs/identification.md, "Validation"). The replay is a free run of the scenario's
/// simulator from rest at the log's first measured position: `closed_loop` runs the scenario's
/// controller on the log's reference column, `open_loop` plays the log's command column into
/// the valve. The sensors give their expected reading (offsets, delays and low-pass as the
/// scenario says, no noise, no quantisation), so the replay is the model's prediction of what
/// the rig's sensors would show on average.
///
/// fit_percent = 100 (1 - ||y - y_hat|| / ||y - mean(y)||) per signal: position,
/// tracking_error (reference minus position), pressure1, pressure2, load_pressure (p1 - p2).
/// The sensor noise caps it: a perfect model leaves the noise, so the cap is
/// 100 (1 - sigma sqrt(n) / ||y - mean(y)||) with sigma the channel's noise (noise_std and the
/// A/D's quantisation, sqrt(2) times one pressure channel's for the load pressure).

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/sim/experiment_log.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::identify {

/// The sensors' noise in each output, SI: sqrt(noise_std^2 + LSB^2 / 12), the A/D's LSB being
/// its span over 2^adc_bits: the weights of the fit and the noise caps of a validation.
struct OutputNoise {
  double position_m = 0.0;
  double pressure1_Pa = 0.0;
  double pressure2_Pa = 0.0;
};
/// Throws std::invalid_argument when a channel has neither noise nor quantisation (the fit
/// needs a scale for it).
[[nodiscard]] OutputNoise output_noise(const sim::SensorParameters& sensors);

/// The model's free run of a log's experiment, one row per log row.
struct Replay {
  std::vector<double> command_V;
  std::vector<double> position_m;    ///< as the position sensor would read it, on average
  std::vector<double> pressure1_Pa;  ///< empty when the log has no pressures
  std::vector<double> pressure2_Pa;
  sim::RunStatus status = sim::RunStatus::kCompleted;
  std::size_t rows = 0;  ///< rows replayed (fewer than the log's when the run failed)
};

/// Replays `log` on `model` (its [identify] table says closed or open loop). Throws
/// std::invalid_argument for a model that cannot replay it (closed loop without a reference
/// column).
[[nodiscard]] Replay replay(const sim::Scenario& model, const sim::ExperimentLog& log);

/// The signals of a validation, in the order reports list them.
inline constexpr std::array<std::string_view, 5> kFitSignals{
    "position", "tracking_error", "pressure1", "pressure2", "load_pressure"};

struct SignalFit {
  std::string signal;
  std::string unit;
  double fit_percent = 0.0;
  double rms_difference = 0.0;  ///< rms(y - y_hat), in the unit
  double noise_cap_percent = 0.0;  ///< the fit a perfect model would reach on this log
  double fraction_of_cap = 0.0;    ///< fit_percent / noise_cap_percent
};

/// The fit of `replayed` to `log`, per signal of kFitSignals the log has (tracking error needs
/// the reference, the pressures both pressure columns); `noise` from output_noise.
[[nodiscard]] std::vector<SignalFit> fit_signals(const sim::ExperimentLog& log,
                                                 const Replay& replayed,
                                                 const OutputNoise& noise);

}  // namespace hydrosteer::identify
