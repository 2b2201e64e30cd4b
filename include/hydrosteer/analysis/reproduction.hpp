#pragma once
/// \file
/// The paper's Section 4 rerun on the simulated rig: tune every controller with the same
/// budget on the nominal scenario, run all controllers (tuned gains and the paper's printed
/// gains) on all four experiments, and the sensitivity study of unmodelled rig effects.
/// Everything here is computation; the app (`hydrosteer reproduce`) writes the files and
/// draws the report. docs/experiments.md describes the protocol.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/analysis/frequency_response.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/realistic_comparison.hpp"
#include "hydrosteer/analysis/stability_report.hpp"
#include "hydrosteer/analysis/tuning.hpp"
#include "hydrosteer/analysis/uncertainty_comparison.hpp"

namespace hydrosteer::analysis {

/// A controller of the comparison with the gains it runs.
struct ComparedController {
  std::string label;         ///< "PID", "ABC", "ABSMC-DO"
  std::string gains_source;  ///< "tuned" or "paper"
  control::ControllerConfig config;
};

/// How the report judges the settling of a controller's adaptive estimates: each estimate (its
/// trace column without "controller_") with the band it must stay in around its final mean,
/// the larger of 5 % of its range and kEstimateBoxBandFraction of its projection box's width.
/// An estimate confined to 1 % of the prior uncertainty its box states has settled, even while
/// the sensor noise moves it inside that band; a drift leaves the band. ABC only: ABSMC-DO's
/// observer is judged against the true disturbance, the other laws adapt nothing.
inline constexpr double kEstimateBoxBandFraction = 0.01;
struct EstimateSettling {
  std::string signal;
  SettlingSpec spec;
};
[[nodiscard]] std::vector<EstimateSettling> estimate_settling(
    const sim::Assembly& experiment, const control::ControllerConfig& config);

/// The paper's printed gains (Section 4.1) as configurations. PID's kp = 0.0005, ki = 0.04,
/// kd = 1.5 have no stated units: they are taken literally in SI (V/m, V/(m s), V s/m), which
/// makes the loop almost open; the report says so. ABC (k1 100, k2 30, k3 50) and ABSMC-DO
/// (k1 200, k2 320, k3 40, eps 0.5, c1 1, c2 2, beta1 4000, beta2 8000, a 0.05, delta 0.1)
/// are the defaults of their gains structs.
[[nodiscard]] std::vector<ComparedController> paper_gains();

/// Where tuning starts: each controller's default gains (for PID the library default, since
/// the paper's printed PID gains have no units).
[[nodiscard]] std::vector<ComparedController> tuning_starts();

/// An effect of the real rig the paper's model leaves out, switched on in a scenario (and,
/// for state acquisition, in the controller's configuration).
struct RigEffect {
  std::string key;
  std::string description;
  std::function<void(sim::Scenario&, control::ControllerConfig&)> apply;
};

/// The seven effects of the sensitivity study, each with the magnitude docs/experiments.md
/// justifies: sensors (A/D quantisation and noise), state estimation, servo-valve dynamics,
/// friction, load stiffness, D/A quantisation, control rate.
[[nodiscard]] std::vector<RigEffect> rig_effects();

/// Switches every effect off: ideal sensors, ideal state, static valve, no friction, no load
/// stiffness, no D/A quantisation, 1 kHz. The sensitivity study's baseline.
void idealise(sim::Scenario& scenario, control::ControllerConfig& config);

struct ReproductionSettings {
  TuningSettings tuning;         ///< budget and seed, the same for every controller
  double transient_s = 0.5;      ///< metrics also reported after this time
  int threads = 0;               ///< 0: all hardware threads
  /// Smoke test: 2 s runs (the force window is cut at 2 s), and the realistic protocol at its
  /// smallest: 2 evaluations per searched gain, only the first tuning and fresh seed.
  bool quick = false;
  /// Tuned gains given by the user (--gains): skips tuning. One per paper controller.
  std::optional<std::vector<control::ControllerConfig>> given_gains;
  /// The realistic-rig comparison (its own tuning protocol); nullopt: not run.
  std::optional<RealisticSettings> realistic = RealisticSettings{};
  /// The frequency responses of the compared controllers (frequency_response_sweeps).
  bool frequency_response = true;
};

/// The report's frequency responses (docs/frequency-response.md, "In the report"): tracking
/// (closed-loop) and compliance (disturbance) of PID, ABC, ABSMC-DO and ARC-LESO at these
/// amplitudes, noise off, on the paper's 4.2.1 rig (the tuned gains; ARC-LESO, which is not
/// tuned there, with its defaults set for that rig: static valve, no latency) and on the
/// realistic 4.2.1 rig (the realistic comparison's tuned gains).
/// 0.25 % of the half stroke, 0.2 mm: 26 steps of the 16-bit A/D, and at 100 Hz a velocity
/// of 0.13 m/s, half the valve's no-load 0.27 m/s (1 % would saturate every law above 50 Hz).
inline constexpr double kReportTrackingAmplitude = 0.0025;
/// 5 % of the stall force, 2.7 kN (2.7 times the paper's 4.2.3 force): the peak displacement
/// of the stiffest loops is then some ten A/D steps.
inline constexpr double kReportForceAmplitude = 0.05;
struct FrequencyResponseSweep {
  std::string rig;           ///< "paper" or "realistic"
  std::string scenario;      ///< the scenario's name
  std::string controller;    ///< "PID", "ABC", "ABSMC-DO", "ARC-LESO"
  std::string gains_source;  ///< where the gains come from
  FrequencyResponse closed_loop;
  FrequencyResponse disturbance;
};
/// The requests the report's sweeps use (quick: 8 points, no refinement).
[[nodiscard]] FrequencyResponseRequest report_sweep_request(ResponseKind what, bool quick,
                                                            int threads);

/// The records the runs need from files, loaded by the caller.
struct ReproductionInputs {
  sim::SampledForce cutting_load;  ///< the prototype's force record
  std::string cutting_load_path;   ///< where it was read from (recorded in the scenario)
};

struct ScenarioRun {
  std::size_t scenario;    ///< index into Reproduction::experiments
  std::size_t controller;  ///< index into Reproduction::controllers
  RunOutcome outcome;
  /// Settling time of each adaptive/observer signal of the controller (name, seconds).
  std::vector<std::pair<std::string, double>> settling_s;
  /// ABSMC-DO: RMS of z2 - D (true compound disturbance) after the transient; NaN otherwise.
  double observer_error_rms_m_per_s3 = 0.0;
  /// max |D'| along the run (finite differences of the true D), m/s^4.
  double disturbance_rate_bound_m_per_s4 = 0.0;
  /// The gain certificate of the controller on the run's scenario (certify_gains, what
  /// `check gains` prints), for the controllers `certified_in_report` names.
  std::optional<GainCertificate> certificate;
};

/// The controllers whose certificate the report shows: ABSMC-DO (the paper's proof is for it).
[[nodiscard]] bool certified_in_report(const control::ControllerConfig& config) noexcept;

struct SensitivityRun {
  std::size_t effect;      ///< 0: ideal baseline, 1..7: rig_effects()[i-1] alone, 8: all
  std::size_t scenario;    ///< 0..2: the Table 2 experiments
  std::size_t controller;  ///< 0..2: PID, ABC, ABSMC-DO (tuned gains)
  sim::RunStatus status = sim::RunStatus::kCompleted;
  TrackingMetrics metrics;  ///< after the transient window, like Table 2's analogue
};

struct Reproduction {
  ReproductionSettings settings;
  std::vector<Experiment> experiments;               ///< 4.2.1 .. 4.2.4
  std::vector<FeasibilityReport> feasibility;        ///< per experiment
  FeasibilityReport paper_reference_feasibility;     ///< the paper's literal 0.1 m, 1 Hz sine
  std::vector<ComparedController> controllers;      ///< tuned PID, ABC, ABSMC-DO, then paper
  std::vector<TunedController> tuning;               ///< per paper controller (empty if given)
  std::vector<ScenarioRun> runs;                     ///< every scenario x controller, traced
  std::vector<std::string> effect_names;             ///< "ideal", effects..., "all"
  std::vector<std::string> effect_descriptions;
  std::vector<SensitivityRun> sensitivity;
  /// The comparison on the realistic rig (absent when settings.realistic is off).
  std::optional<RealisticComparison> realistic;
  /// The comparison over the uncertainty set U (issue 24) and its one-change-at-a-time table,
  /// filled by the caller (app::compare_over_uncertainty; U is a campaign file); absent: not run.
  std::optional<UncertaintyComparison> uncertainty;
  std::vector<ChangeRow> uncertainty_changes;
  std::vector<std::string> uncertainty_parameter_keys;
  /// Per controller of `uncertainty`, the replay of its worst held-out run: a scenario file
  /// the caller wrote, and the command that reruns it.
  std::vector<std::string> uncertainty_worst_replays;
  /// The frequency responses (empty when settings.frequency_response is off; the realistic
  /// rig's only with the realistic comparison).
  std::vector<FrequencyResponseSweep> frequency_responses;
};

/// progress(stage, done, total): stage is "tuning PID" etc., "runs", "sensitivity",
/// "frequency responses".
using ReproductionProgress = std::function<void(const std::string&, int, int)>;

[[nodiscard]] Reproduction reproduce(const ReproductionSettings& settings,
                                     const ReproductionInputs& inputs,
                                     const ReproductionProgress& progress = {});

/// Every metric, tuning result, certificate and table as one JSON document (deterministic:
/// same inputs and build, same bytes), with the "version" and "git_commit" that made it. Trace file names are given per run by `trace_stem`.
[[nodiscard]] std::string reproduction_json(
    const Reproduction& reproduction,
    const std::function<std::string(const ScenarioRun&)>& trace_stem);

/// One window's metrics as a JSON object (the layout of metrics.json's "whole_run" and
/// "after_transient"; NaN is null): summary.json carries the same object, written here once.
[[nodiscard]] std::string tracking_metrics_json(const TrackingMetrics& metrics);

/// Tuned gains as a JSON document {"controllers": [...]} (one object per controller with its
/// "type" and every gain). io::parse_gains_json (io/gains_file.hpp) reads it back.
[[nodiscard]] std::string gains_json(const std::vector<control::ControllerConfig>& gains);

/// The compared controller's label for a configuration ("PID" for PidGains ...).
[[nodiscard]] std::string controller_label(const control::ControllerConfig& config);

}  // namespace hydrosteer::analysis
