#pragma once
/// \file
/// The `hydrosteer freqresp` pipeline (docs/frequency-response.md): one function, a request
/// and a result, no printing. Three modes:
///   - a sweep of the nonlinear simulation (analysis::measure_frequency_response) of the
///     scenario (file or built-in name, with its --set overrides, controller and gains);
///   - from measured data (`log`): H1 and coherence of a rig log's columns
///     (analysis::estimate_h1), with the scenario's sweep laid over it when a scenario (the
///     rig's model, e.g. the identified one) is given;
///   - a step test (`step`): smooth steps of the amplitudes, with their step metrics.
/// Writes into out_dir, as one all-or-nothing set: freqresp.json and freqresp.csv (sweep, log),
/// linearised_loop.mat and linearised_loop.json (when the loop was linearised), step.json and
/// step.csv (step). The figure (bode.png/.svg, step.png/.svg) is drawn from these files by
/// python/plot_freqresp.py (the CLI runs it).
///
/// Invalid input is thrown before anything is run or written (io::InputError, naming the
/// option, file, line or column; io::OutputError for an unusable out_dir): exit_code_for.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/frequency_response.hpp"
#include "hydrosteer/analysis/spectral_estimate.hpp"
#include "hydrosteer/analysis/step_response.hpp"
#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/app/scenario_source.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::app {

/// The scenario freqresp uses without --config.
inline constexpr std::string_view kDefaultFreqrespScenario = "nominal";

/// Which columns of a rig log are the time, the input and the output (header names). The
/// defaults are hydrosteer's own trace.csv's (as the identification's [identify] columns).
struct LogColumns {
  std::string time = "time_s";
  std::string input = "reference_position_m";  ///< closed-loop; actuator: a command column
  std::string output = "measured_position_m";
};

struct FreqrespRequest {
  /// The scenario (config empty: kDefaultFreqrespScenario; with a log, empty: no model).
  ScenarioSource scenario;
  analysis::FrequencyResponseRequest measurement;
  std::filesystem::path out_dir = "out/freqresp";
  io::MatVersion mat_version = io::MatVersion::kV5;
  /// Measured data: a CSV log (closed-loop: input -> output; actuator: command -> the output
  /// position's derivative). Empty: the simulation's sweep.
  std::filesystem::path log;
  LogColumns columns;
  analysis::SpectralSettings spectral;
  /// A step test instead of the sweep: smooth steps of measurement.amplitudes (fractions of
  /// the half stroke) from the initial position, this long after the step.
  bool step = false;
  double step_duration_s = 1.0;
  double step_time_constant_s = 0.002;  ///< the smooth step's filter
};

struct StepRun {
  std::string label;
  double height_m = 0.0;
  std::vector<double> time_s, position_m, reference_m;
  analysis::StepMetrics metrics;
};

struct FreqrespResult {
  ExitCode code = ExitCode::kOk;
  std::string text;  ///< what to print
  std::vector<std::filesystem::path> files;
  std::optional<analysis::FrequencyResponse> response;  ///< sweep and log modes
  std::vector<StepRun> steps;                           ///< step mode
  std::string scenario;  ///< the scenario's name ("rig log" for a log alone)
};

/// Runs the request. Throws io::InputError (bad options, scenario, log), io::OutputError.
[[nodiscard]] FreqrespResult freqresp(const FreqrespRequest& request);

}  // namespace hydrosteer::app
