#pragma once
/// \file
/// Running one experiment: an experiment is the scenario's assembly (sim/assembly.hpp: the
/// true plant, the design plant, the reference and disturbance built once). Running a
/// controller on it gives the run's outcome: its metrics (the one metrics implementation,
/// analysis/metrics.hpp) and, on request, its trace and the true compound disturbance.
/// `hydrosteer simulate` (app::run_scenario) and `hydrosteer reproduce` both run here.
///
/// No I/O here: a scenario whose reference or force comes from a CSV file gets the samples
/// from the caller (the io layer loads them), in `sim::LoadedInputs`.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"
#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::analysis {

using sim::LoadedInputs;
/// An experiment is a scenario's assembly; the controllers are designed on its design plant.
using Experiment = sim::Assembly;

/// The scenario's assembly, with CVODE as the reference integrator (integrator = "cvode").
[[nodiscard]] Experiment make_experiment(const sim::Scenario& scenario,
                                         const LoadedInputs& inputs = {});

struct RunOptions {
  double transient_s = 0.5;   ///< metrics "after transient" start here
  bool record_trace = false;  ///< keep the full trace
  /// With record_trace: also compute the true compound disturbance along the trace.
  bool compound_disturbance = true;
};

/// The outcome of one run, whoever started it (simulate, reproduce, tuning, tests).
struct RunOutcome {
  sim::RunResult result;
  std::string controller_name;  ///< the gains' kTypeName ("pid", ...), or "open_loop"
  RunMetrics metrics;
  std::optional<sim::TraceRecorder> trace;
  /// D_k = x3'(t_k) - f0(x_k) - g0(x_k) u_k per trace row (paper eq. 20), empty without trace.
  std::vector<double> compound_disturbance_m_per_s3;
};

/// The true compound disturbance of paper eq. (20) along a recorded trace: the true jerk
/// x3' of the full plant (its exact directional derivative along the state's rate, with the
/// held voltage and the external force) minus what the nominal third-order design model
/// (eq. 8, with the design plant) predicts, f0(x) + g0(x) u. It lumps parameter error,
/// everything the design model leaves out and the external force terms: what an ideal
/// disturbance observer would estimate.
[[nodiscard]] std::vector<double> compound_disturbance(const model::Plant& truth,
                                                       const model::DesignModel& design,
                                                       const sim::TraceRecorder& trace);

/// The bound rho on |D'| along a compound disturbance sampled at `period_s`: the 99th
/// percentile of |D_k+1 - D_k| / T (the largest few rates are the D jumps of a force window's
/// edges and of saturation, which no smooth bound covers). 0 for fewer than 3 samples.
[[nodiscard]] double disturbance_rate_bound(const std::vector<double>& disturbance_m_per_s3,
                                            double period_s);

/// Runs one concrete controller on the experiment.
template <control::ControllerLike C>
RunOutcome run_controller(const Experiment& experiment, C& controller, const RunOptions& options);

/// Builds the controller a configuration describes (Assembly::controller: designed on the
/// experiment's design plant) and runs it. Throws std::invalid_argument for invalid gains.
[[nodiscard]] RunOutcome run(const Experiment& experiment, const control::ControllerConfig& config,
                             const RunOptions& options = {});

/// Runs the scenario as it stands: its own controller, or its open-loop voltage profile.
[[nodiscard]] RunOutcome run(const Experiment& experiment, const RunOptions& options = {});

// --- implementation ---------------------------------------------------------------------------

namespace detail {
template <class A, class B>
struct TeeObserver {
  A& first;
  B& second;
  void on_tick(const sim::TickRecord& tick, std::span<const double> signals) noexcept {
    first.on_tick(tick, signals);
    second.on_tick(tick, signals);
  }
};
}  // namespace detail

template <control::ControllerLike C>
RunOutcome run_controller(const Experiment& experiment, C& controller, const RunOptions& options) {
  sim::Simulator simulator = experiment.simulator();
  MetricsObserver metrics(options.transient_s);
  RunOutcome outcome;
  if (options.record_trace) {
    sim::TraceRecorder trace = sim::TraceRecorder::for_run<C>(simulator);
    detail::TeeObserver<MetricsObserver, sim::TraceRecorder> tee{metrics, trace};
    outcome.result = simulator.run(controller, tee);
    if (options.compound_disturbance) {
      outcome.compound_disturbance_m_per_s3 = compound_disturbance(
          simulator.plant(), model::DesignModel::from(experiment.design_plant()), trace);
    }
    outcome.trace.emplace(std::move(trace));
  } else {
    outcome.result = simulator.run(controller, metrics);
  }
  outcome.metrics = metrics.result();
  return outcome;
}

}  // namespace hydrosteer::analysis
