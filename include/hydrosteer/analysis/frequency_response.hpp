#pragma once
/// \file
/// Frequency response of the nonlinear simulation: the valve, the actuator, the closed position
/// loop and its compliance, by stepped sines (or one multisine), at amplitudes stated as
/// fractions of the rated input; and the same of the linearised loop
/// (analysis/linearised_loop.hpp) at the same frequencies, for comparison.
///
/// What is measured (`ResponseKind`; input -> output, the rated input that amplitudes are
/// fractions of, the gain that 0 dB stands for):
///   valve        held command u (V) -> spool position x_v (m); rated: the valve's voltage
///                range u_max; 0 dB = the static spool gain k_xv = x_v,max / u_max.
///   actuator     held command u (V) -> piston velocity v (m/s), open loop; rated u_max;
///                0 dB = the no-load velocity gain K_v sqrt(p_s - p_r) / A. Its -90 degree
///                frequency is the hydraulic natural frequency (a second order's phase is -90
///                degrees at w_n whatever its damping); its damping ratio is read off the
///                resonance peak M = 1 / (2 zeta sqrt(1 - zeta^2)).
/// The operating point is the scenario's initial position (simulation.initial_position_m): the
/// loop starts at rest there, a reference sine oscillates about it, the force acts with r held
/// there, and the linearised loop is taken there.
///
///   closed-loop  reference r (m) -> true piston position x (m), with the scenario's controller,
///                sensors (noise, latency, filters) and period; rated: half the stroke;
///                0 dB = 1 m/m.
///   disturbance  external force F_L (N) -> displacement in the force's direction, -x (m): the
///                loop's compliance; r = 0; rated: the stall force (p_s - p_r) A; 0 dB = 1 m/N.
///
/// Stepped sine, per frequency f (one run from rest each, in parallel):
///   - the frequency is moved to the nearest f' whose M periods span exactly N control periods
///     (f' = M / (N T)), so a block of N samples holds whole periods and the discrete Fourier
///     sums are exact for the fundamental and orthogonal to the harmonics;
///   - the run settles for max(settle_time_s, settle_periods / f), then measures blocks of N
///     samples (M = max(measure_periods, ceil(min_block_s f)) periods) until two successive
///     blocks' responses differ by less than settle_tolerance (relative); the last block is the
///     result, `settled` false when max_blocks did not get there;
///   - input and output phasors are the fundamentals of the block: the sampled output's
///     Y = (2/N) sum y_k e^{-j w k T}; a held voltage's (valve, actuator) is the fundamental of
///     the staircase the valve sees, U = (2/N) sum u_k e^{-j w k T} (1 - e^{-j w T}) / (j w T),
///     so the response is the valve's and the actuator's own, without the D/A's half-period
///     delay; a reference's is its samples' (the controller reads samples only); a force's is
///     the sine's own;
///   - distortion = sqrt(sum_{h=2..H} |Y_h|^2) / |Y_1| (total harmonic distortion of the output,
///     harmonics below the Nyquist frequency).
/// Multisine: one run of a periodic sum of sines at the grid's frequencies moved to the bins of
/// a period of N T (resolution_factor bins per smallest line spacing; distinct bins, Schroeder
/// phases, the peak of the sum = the amplitude);
/// after settling, P periods are transformed (FFTW) and averaged; distortion is the output's
/// RMS at the bins next to each line that carry no input, relative to the line's output.
///
/// The curve's features: the low-frequency gain (the lowest frequency's), the -3 dB frequency
/// (first drop 3 dB below it, interpolated linearly in dB against log f), the -90 degree
/// frequency (first phase at or below -90 degrees, phase unwrapped from the lowest frequency,
/// interpolated linearly against log f), the resonance peak (largest gain above the
/// low-frequency gain, by a parabola through the three points around the largest). With
/// `refine_crossings`, each crossing is then narrowed by bisection with further stepped-sine
/// points until the bracket is below crossing_tolerance (relative); those points join the
/// curve.
///
/// No files, no printing: the io layer writes freqresp.csv/json, the figure is Python's.

#include <array>
#include <complex>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/analysis/linearised_loop.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/sim/assembly.hpp"

namespace hydrosteer::analysis {

enum class ResponseKind { kValve, kActuator, kClosedLoop, kDisturbance };
/// The names `--what` takes, in enum order (the one list).
inline constexpr std::array<std::string_view, 4> kResponseKindNames{"valve", "actuator",
                                                                    "closed-loop", "disturbance"};
[[nodiscard]] std::string_view to_string(ResponseKind kind) noexcept;
[[nodiscard]] std::optional<ResponseKind> parse_response_kind(std::string_view name) noexcept;

/// How the response was measured: the two test signals of the simulation (the names
/// `--excitation` takes), or an estimate from measured data (analysis/spectral_estimate.hpp).
enum class Excitation { kSteppedSine, kMultisine, kMeasuredH1 };
inline constexpr std::array<std::string_view, 2> kExcitationNames{"stepped-sine", "multisine"};
[[nodiscard]] std::string_view to_string(Excitation excitation) noexcept;
[[nodiscard]] std::optional<Excitation> parse_excitation(std::string_view name) noexcept;

/// The input and output of a kind on a scenario (see the file comment).
struct ResponseSignals {
  std::string input;             ///< e.g. "command_V"
  std::string output;            ///< e.g. "spool_position_m"
  std::string input_unit, output_unit, gain_unit;
  double rated_input = 0.0;      ///< in input units: amplitudes are fractions of it
  double reference_gain = 1.0;   ///< the gain that is 0 dB, in gain units
  std::string reference_gain_text;  ///< what 0 dB is, e.g. "the static spool gain k_xv"
};
[[nodiscard]] ResponseSignals response_signals(ResponseKind kind, const sim::Scenario& scenario);

struct SteppedSineSettings {
  double settle_time_s = 1.0;
  int settle_periods = 10;
  int measure_periods = 4;
  double min_block_s = 0.2;
  double settle_tolerance = 1.0e-3;  ///< relative change of the response between two blocks
  int max_blocks = 20;
  int harmonics = 5;   ///< distortion from harmonics 2..harmonics
};

struct MultisineSettings {
  /// The period holds this many bins per smallest spacing of the grid's lines (the lines then
  /// sit within 1/(2 resolution_factor) of a spacing of the grid frequencies).
  int resolution_factor = 4;
  double settle_time_s = 2.0;
  int measured_periods = 4;
  /// A line is settled when its response changed by less than this (relative) between the
  /// last two measured periods.
  double settle_tolerance = 1.0e-2;
};

struct FrequencyResponseRequest {
  ResponseKind what = ResponseKind::kClosedLoop;
  Excitation excitation = Excitation::kSteppedSine;
  std::vector<double> amplitudes{0.05};  ///< fractions of the rated input, each in (0, 1]
  /// The range, log-spaced; NaN: the kind's default_frequency_range.
  double from_Hz = std::numeric_limits<double>::quiet_NaN();
  double to_Hz = std::numeric_limits<double>::quiet_NaN();
  int points = 40;
  SteppedSineSettings stepped;
  MultisineSettings multisine;
  /// The scenario's sensor noise. Off by default: the response is the deterministic loop's
  /// (quantisation, latency, filters, offsets stay); a stepped sine through noise needs far
  /// more periods for the same accuracy (on: points whose blocks disagree by more than the
  /// tolerance are flagged unsettled, as a rig test would be).
  bool measurement_noise = false;
  bool refine_crossings = true;          ///< stepped sine only
  double crossing_tolerance = 1.0e-3;
  /// Also the linearised loop at rest at the same frequencies (closed-loop and disturbance need
  /// a controller that exposes its state; otherwise the result says why there is none).
  bool linearised = true;
  RestLinearisationSettings rest;
  int threads = 0;                       ///< 0: one per hardware thread
  std::string label;                     ///< curve label prefix (e.g. the controller's name)
};

/// The range a kind is swept over by default: valve 1-200 Hz (the Table 1 spool's 24 Hz and a
/// decade above), actuator 5-400 Hz (the 122 Hz hydraulic resonance), closed-loop 0.5-100 Hz,
/// disturbance 0.5-200 Hz (past the resonance); the top at most 0.4 / T.
struct FrequencyRange {
  double from_Hz = 0.0;
  double to_Hz = 0.0;
};
[[nodiscard]] FrequencyRange default_frequency_range(ResponseKind kind, double control_period_s);
/// The request with a NaN from_Hz or to_Hz replaced by the kind's default.
[[nodiscard]] FrequencyResponseRequest with_default_range(FrequencyResponseRequest request,
                                                          double control_period_s);

/// Every rule the request must satisfy on this scenario (option name and what would be valid),
/// or empty. The frequency range must lie in (0, 0.4 / T] (above, a stepped sine has fewer
/// than 2.5 samples per period).
[[nodiscard]] std::vector<std::string> validate(const FrequencyResponseRequest& request,
                                                const sim::Scenario& scenario);

struct ResponsePoint {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double frequency_Hz = kNaN;       ///< the frequency actually measured (moved to whole periods)
  std::complex<double> response{kNaN, kNaN};  ///< output / input phasor, gain units
  double gain = kNaN;               ///< |response|
  double gain_dB = kNaN;            ///< 20 log10(gain / reference_gain)
  double phase_deg = kNaN;          ///< unwrapped along the curve from the lowest frequency
  double distortion = kNaN;         ///< see the file comment
  double coherence = kNaN;          ///< from measured data (analysis/spectral_estimate.hpp)
  double input_amplitude = kNaN;    ///< |U|, input units
  double output_amplitude = kNaN;   ///< |Y|, output units
  double saturated_fraction = kNaN; ///< of the measured samples with the command at its limit
  bool settled = false;
  int blocks = 0;                   ///< measurement blocks run
  double settle_change = kNaN;      ///< relative change between the last two blocks
  bool refinement = false;          ///< added by the crossing refinement
};

struct ResponseFeatures {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double low_frequency_gain_dB = kNaN;
  double minus_3dB_Hz = kNaN;       ///< NaN: no 3 dB drop within the range
  double minus_90deg_Hz = kNaN;     ///< NaN: the phase stays above -90 degrees
  double peak_gain_dB = kNaN;       ///< largest gain (interpolated), absolute dB
  double peak_Hz = kNaN;
  double resonance_peak_dB = kNaN;  ///< peak_gain_dB - low_frequency_gain_dB (>= 0)
  /// actuator: the -90 degree frequency, and the damping from the resonance peak.
  double natural_frequency_Hz = kNaN;
  double damping_ratio = kNaN;
};

struct ResponseCurve {
  std::string label;              ///< "5 %", or "PID, 5 %" with a request label
  double amplitude_fraction = 0.0;
  double amplitude = 0.0;         ///< input units
  bool linearised = false;        ///< from the linearised loop (no amplitude)
  std::vector<ResponsePoint> points;  ///< ascending frequency
  ResponseFeatures features;
};

/// How a curve differs from the first (smallest-amplitude) one.
struct AmplitudeEffect {
  std::string label;
  double max_gain_change_dB = 0.0;   ///< the largest |change| over the first curve's frequencies
  double gain_change_at_minus_3dB_dB = ResponseFeatures::kNaN;  ///< at the first's -3 dB frequency
  double minus_3dB_shift_percent = ResponseFeatures::kNaN;
  double minus_90deg_shift_percent = ResponseFeatures::kNaN;
};

/// How closely a model's curve lies over a rig log's H1 (`compare_with_log`): the differences
/// model - log at the log's lines whose coherence is at least `min_coherence`.
struct LogAgreement {
  double min_coherence = 0.9;
  int lines = 0;                            ///< the log's lines compared
  double from_Hz = ResponseFeatures::kNaN;  ///< the lowest and highest line compared
  double to_Hz = ResponseFeatures::kNaN;
  double max_gain_difference_dB = ResponseFeatures::kNaN;    ///< largest |model - log|
  double max_phase_difference_deg = ResponseFeatures::kNaN;  ///< largest |model - log|
  double rms_gain_difference_dB = ResponseFeatures::kNaN;
  double rms_phase_difference_deg = ResponseFeatures::kNaN;
};

/// The model curve (ascending frequency, interpolated linearly in log frequency: gain in dB,
/// unwrapped phase) against the log's H1 at its lines: the excited bins (`settled`) whose input
/// amplitude is at least both neighbours' (a line between bins leaks into its neighbours with a
/// Hann window, and there H1 is the line's response at the line's frequency, not the bin's),
/// with coherence >= min_coherence, inside the model's range.
[[nodiscard]] LogAgreement compare_with_log(const ResponseCurve& log, const ResponseCurve& model,
                                            double min_coherence = 0.9);

struct FrequencyResponse {
  ResponseKind what = ResponseKind::kClosedLoop;
  Excitation excitation = Excitation::kSteppedSine;
  ResponseSignals signals;
  double control_period_s = 0.0;
  std::string controller;                 ///< the gains' type name, or "open_loop"
  std::vector<ResponseCurve> curves;      ///< one per amplitude
  std::vector<AmplitudeEffect> amplitude_effects;  ///< curves[1..] against curves[0]
  std::optional<ResponseCurve> linearised_curve;
  LinearisedLoop linearised;              ///< the model it came from (or why there is none)
  /// Largest differences between curves[0] and the linearised curve up to curves[0]'s -3 dB
  /// frequency (the whole range if it has none): the small-signal check.
  double linear_max_gain_difference_dB = ResponseFeatures::kNaN;
  double linear_max_phase_difference_deg = ResponseFeatures::kNaN;
  /// With a rig log and a model (`freqresp --log --rig`): the model's first curve over the log's.
  std::optional<LogAgreement> model_vs_log;
  std::vector<std::string> notes;         ///< what the reader must know (unsettled points, ...)
};

/// Measures the response on `experiment`'s scenario with `config` (closed-loop, disturbance;
/// nullptr: the scenario's own controller) or open loop (valve, actuator: `config` ignored).
/// Throws std::invalid_argument for an invalid request (validate's first message) or gains.
[[nodiscard]] FrequencyResponse measure_frequency_response(
    const sim::Assembly& experiment, const control::ControllerConfig* config,
    const FrequencyResponseRequest& request);

/// The features of a curve's points (ascending frequency), as defined above; `actuator` adds
/// the natural frequency and damping.
[[nodiscard]] ResponseFeatures response_features(const std::vector<ResponsePoint>& points,
                                                 bool actuator);

/// Fills gain_dB and the unwrapped phase of `points` (ascending frequency) from their
/// responses.
void finish_points(std::vector<ResponsePoint>& points, double reference_gain);

/// The response as freqresp.json's text (the layout io/frequency_response_writers.hpp
/// documents; NaN is null); `reproduce`'s metrics.json embeds the same objects.
[[nodiscard]] std::string frequency_response_json(const FrequencyResponse& response,
                                                  std::string_view scenario_name);

/// n log-spaced frequencies from `from_Hz` to `to_Hz` (n = 1: from_Hz).
[[nodiscard]] std::vector<double> log_frequencies(double from_Hz, double to_Hz, int n);

}  // namespace hydrosteer::analysis
