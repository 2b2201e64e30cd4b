#pragma once
/// \file
/// One experiment made runnable: a scenario, the plant the controllers are designed for, and
/// the reference and disturbance built from the scenario's specs. Running a controller on it
/// gives the run's metrics and, on request, its trace and the true compound disturbance.
///
/// No I/O here: a scenario whose reference or force comes from a CSV file gets the samples
/// from the caller (the io layer loads them), in `LoadedInputs`.

#include <optional>
#include <span>
#include <vector>

#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"
#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::analysis {

/// Samples for a scenario's CSV specs, loaded by the io layer.
struct LoadedInputs {
  std::optional<sim::SampledReference> reference;  ///< for a CsvReferenceSpec
  std::optional<sim::SampledForce> force;          ///< for a CsvForceSpec
};

struct Experiment {
  sim::Scenario scenario;
  /// The plant the controllers are designed (and tuned) for: the nominal plant. In 4.2.2 the
  /// true plant (scenario.plant) is heavier, the design plant is not.
  model::PlantParameters design_plant;
  sim::Reference reference;
  sim::Disturbance disturbance;
};

/// Builds the reference from its spec; a CsvReferenceSpec takes `loaded` (throws
/// std::invalid_argument when it is missing). Multi-sines are scaled over [0, horizon_s].
[[nodiscard]] sim::Reference build_reference(const sim::ReferenceSpec& spec, double horizon_s,
                                             const std::optional<sim::SampledReference>& loaded);
/// Builds the disturbance; random forces are scaled over their window (clipped to the run).
[[nodiscard]] sim::Disturbance build_disturbance(const sim::DisturbanceSpec& spec,
                                                 double horizon_s,
                                                 const std::optional<sim::SampledForce>& loaded);

[[nodiscard]] Experiment make_experiment(const sim::Scenario& scenario,
                                         const model::PlantParameters& design_plant,
                                         const LoadedInputs& inputs = {});

/// A fresh simulator for the experiment's true plant.
[[nodiscard]] sim::Simulator make_simulator(const Experiment& experiment);

struct RunOptions {
  double transient_s = 0.5;   ///< metrics "after transient" start here
  bool record_trace = false;  ///< keep the full trace and the true compound disturbance
};

struct RunOutcome {
  sim::RunResult result;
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

/// Runs one concrete controller on the experiment.
template <control::ControllerLike C>
RunOutcome run_controller(const Experiment& experiment, C& controller, const RunOptions& options);

/// Builds the controller a configuration describes (designed for experiment.design_plant) and
/// runs it. Throws std::invalid_argument for invalid gains.
[[nodiscard]] RunOutcome run(const Experiment& experiment, const control::ControllerConfig& config,
                             const RunOptions& options = {});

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
  sim::Simulator simulator = make_simulator(experiment);
  MetricsObserver metrics(options.transient_s);
  RunOutcome outcome;
  if (options.record_trace) {
    sim::TraceRecorder trace = sim::TraceRecorder::for_run<C>(simulator);
    detail::TeeObserver<MetricsObserver, sim::TraceRecorder> tee{metrics, trace};
    outcome.result = simulator.run(controller, tee);
    outcome.compound_disturbance_m_per_s3 = compound_disturbance(
        simulator.plant(), model::DesignModel::from(experiment.design_plant), trace);
    outcome.trace.emplace(std::move(trace));
  } else {
    outcome.result = simulator.run(controller, metrics);
  }
  outcome.metrics = metrics.result();
  return outcome;
}

}  // namespace hydrosteer::analysis
