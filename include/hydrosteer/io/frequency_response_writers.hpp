#pragma once
/// \file
/// The files of `hydrosteer freqresp` and of an exported linearised loop (formats only; the
/// numbers come from analysis/frequency_response.hpp and analysis/linearised_loop.hpp).
///
/// freqresp.json ("format": "hydrosteer-freqresp-1"; its text is
/// analysis::frequency_response_json, which `reproduce`'s metrics.json embeds too):
///   {"format", "version", "git_commit", "scenario", "what", "excitation", "controller",
///    "control_period_s", "input": {"name", "unit", "rated"}, "output": {"name", "unit"},
///    "gain_unit", "zero_dB_gain", "zero_dB_is",
///    "curves": [{"label", "amplitude_fraction", "amplitude", "linearised",
///                "features": {"low_frequency_gain_dB", "minus_3dB_Hz", "minus_90deg_Hz",
///                             "peak_gain_dB", "peak_Hz", "resonance_peak_dB",
///                             "natural_frequency_Hz", "damping_ratio"},
///                "points": [{"frequency_Hz", "gain", "gain_dB", "phase_deg", "distortion",
///                            "coherence", "input_amplitude", "output_amplitude",
///                            "saturated_fraction", "settled", "blocks", "settle_change",
///                            "refinement"}]}],
///    "amplitude_effects": [{"label", "max_gain_change_dB", "gain_change_at_minus_3dB_dB",
///                           "minus_3dB_shift_percent", "minus_90deg_shift_percent"}],
///    "linearised": {"available", "reason", "operating_point", "max_gain_difference_dB",
///                   "max_phase_difference_deg", "curve": {... as a curve}},
///    "model_vs_log": {"min_coherence", "lines", "from_Hz", "to_Hz", "max_gain_difference_dB",
///                     "max_phase_difference_deg", "rms_gain_difference_dB",
///                     "rms_phase_difference_deg"}   (only with a rig log and a model),
///    "notes": [...]}
/// Frequencies are in Hz and every frequency key ends in _Hz; a value that could not be
/// determined (no -3 dB drop in the range, a failed point) is null.
///
/// freqresp.csv: one row per point and curve, columns as kFrequencyResponseCsvColumns.
///
/// The linearised loop (.json "format": "hydrosteer-state-space-1", and .mat): two systems,
/// `closed_loop` and `open_loop_at_command` (analysis/linearised_loop.hpp), each with
/// A, B, C, D (matrices; JSON: arrays of rows), Ts (s), state_names, input_names and
/// output_names (MAT: n x 1 cell arrays of char), and `operating_point` (tick, time_s,
/// description, held_switching, command_saturated, gain_margin_dB: check gains' margin at
/// that point, NaN/null for a rest point). In MATLAB or Octave:
///   m = load('linearised_loop.mat'); s = m.closed_loop;
///   sys = ss(s.A, s.B, s.C, s.D, s.Ts, 'StateName', s.state_names, ...
///            'InputName', s.input_names, 'OutputName', s.output_names);

#include <array>
#include <filesystem>
#include <string>
#include <string_view>

#include "hydrosteer/analysis/frequency_response.hpp"
#include "hydrosteer/analysis/linearised_loop.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

inline constexpr std::array<std::string_view, 16> kFrequencyResponseCsvColumns{
    "curve",          "label",           "amplitude_fraction", "linearised",
    "frequency_Hz",   "gain",            "gain_dB",            "phase_deg",
    "distortion",     "coherence",       "settled",            "refinement",
    "saturated_fraction", "input_amplitude", "output_amplitude", "settle_change"};

/// freqresp.csv's text.
[[nodiscard]] std::string frequency_response_csv(const analysis::FrequencyResponse& response);

/// The linearised loop as JSON text.
[[nodiscard]] std::string linearised_loop_json(const analysis::LinearisedLoop& loop);
/// The linearised loop as a .mat (through the matio plug-in); throws io::OutputError.
void write_linearised_loop_mat(const std::filesystem::path& file,
                               const analysis::LinearisedLoop& loop,
                               MatVersion version = MatVersion::kV5);

}  // namespace hydrosteer::io
