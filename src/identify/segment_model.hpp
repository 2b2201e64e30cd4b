#pragma once
// Private to the identify component: the pieces of the multiple-shooting fit that Ceres sees.
// FreeParameters maps the normalised parameter vector theta onto a scenario; SegmentModel
// predicts one segment's outputs from theta and the segment's normalised initial state z with
// the simulator's own plant step, and returns the normalised residuals.

#include <array>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hydrosteer/sim/experiment_log.hpp"
#include "hydrosteer/model/plant_state.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/scenario_fields.hpp"

namespace hydrosteer::identify::detail {

using sim::ExperimentLog;

/// One free parameter and how it is normalised: theta = log(p / start) for a parameter bounded
/// away from zero (lower > 0; its interval is then relative and its estimate never crosses
/// zero), theta = (p - start) / scale otherwise. The latency is one of them: the predicted
/// measurements read the plant's trajectory that many periods before their row.
struct ContinuousParameter {
  sim::ResolvedFreeParameter resolved;  ///< the coordinate's start, search interval, admissible
  /// The key's own start and search interval, as the rig file gives them (what is reported);
  /// the same as `resolved` except for the Stribeck excess.
  sim::ResolvedFreeParameter key;
  std::string what;
  sim::ScenarioField field;  ///< unset (no ref) for the latency
  bool latency = false;
  /// The static (Stribeck) friction's coordinate: its value is the excess static - Coulomb
  /// friction, >= 0, so that the plant's rule static >= Coulomb is a box bound of the fit. Fitted
  /// as the static friction itself, an iterate below Coulomb had to be projected onto it, where
  /// the cost no longer depends on the coordinate: a flat region a fit could enter and never
  /// leave (no gradient), ending with no Stribeck peak and a biased Coulomb and viscous friction
  /// (the coverage runs of docs/identification.md found it in 8 of 13 draws).
  bool stribeck_excess = false;
  bool logarithmic = false;
  double scale = 1.0;  ///< linear ones: (upper - lower) / 100
  [[nodiscard]] double value(double theta) const;
  [[nodiscard]] double theta(double value) const;
  /// d value / d theta at theta.
  [[nodiscard]] double slope(double theta) const;
};

/// The free parameters of a rig file, all estimated by the least squares.
struct FreeParameters {
  std::vector<ContinuousParameter> continuous;
  std::optional<std::size_t> latency_index;  ///< the latency's coordinate, when it is free
  std::optional<std::size_t> coulomb_index;  ///< Coulomb friction's coordinate, when it is free
  /// The Coulomb friction of the rig file, added to the Stribeck excess when it is not free.
  double fixed_coulomb_N = 0.0;
  double fixed_latency_periods = 0.0;        ///< the rig file's latency, when it is not
  double max_latency_periods = 0.0;          ///< the largest the fit may try
  /// Writes theta into `scenario` (its free keys; not the latency, see latency_periods).
  void apply(std::span<const double> theta, sim::Scenario& scenario) const;
  /// The latency at theta, in control periods.
  [[nodiscard]] double latency_periods(std::span<const double> theta) const;
  /// The value of coordinate i's key at theta (the static friction for the Stribeck excess).
  [[nodiscard]] double key_value(std::span<const double> theta, std::size_t i) const;
  /// d key_value(i) / d theta_j at theta.
  [[nodiscard]] double key_slope(std::span<const double> theta, std::size_t i, std::size_t j) const;
};

[[nodiscard]] FreeParameters resolve_free_parameters(const sim::Scenario& rig);

/// Output channels of the fit, each normalised by its sensor's noise.
struct OutputWeights {
  double position = 1.0;  ///< 1 / sigma, 1/m
  double pressure1 = 1.0;  ///< 1 / sigma, 1/Pa
  double pressure2 = 1.0;
  bool pressures = true;   ///< the log has both pressures
  [[nodiscard]] std::size_t count() const noexcept { return pressures ? 3 : 1; }
};

/// Normalisation of a segment's initial plant state: z = (state - centre) / scale, for the
/// position, velocity and both pressures. The spool's state is no parameter: the spool is
/// driven by the command alone, so its state at a segment's start follows from the log's
/// commands before it (SpoolWarmup).
struct StateScaling {
  std::size_t size = 4;
  model::PlantState centre;
  model::PlantState scale;
  [[nodiscard]] model::PlantState state(std::span<const double> z) const;
  void normalise(const model::PlantState& state, std::span<double> z) const;
};

/// What every segment shares: the log, the free parameters, the scenario theta is applied to
/// (its latency and its fixed sub-step count set), a base assembly to build the segment
/// simulators from, the weights.
struct FitContext {
  const ExperimentLog* log = nullptr;
  const FreeParameters* free = nullptr;
  sim::Scenario base;                          ///< the rig, latency in place, trivial reference
  std::shared_ptr<const sim::Assembly> assembly;  ///< built from `base`
  OutputWeights weights;
  StateScaling scaling;
  std::size_t segment_samples = 0;  ///< L: plant instants per segment
  /// Rows of a segment that are not compared: ceil(largest latency), so that every compared
  /// row start + i (i >= skipped_rows) reads the segment's own trajectory at any latency tried.
  std::size_t skipped_rows = 0;
  /// Periods of the log's command run through the spool (a second-order valve) before each
  /// segment, from rest at the command's steady opening, to give the spool's state at the
  /// segment's start: several of its slowest time constants, so the start's own error has
  /// died out.
  std::size_t spool_warmup = 0;
  [[nodiscard]] std::size_t compared_rows() const noexcept { return segment_samples - skipped_rows; }
};

/// One segment: plant instants [start, start + L); log rows start + skipped_rows ... start + L - 1
/// compared with the trajectory a latency earlier (cubic Hermite between the instants, the
/// plant's own rates at both ends, for a fraction of a period).
class SegmentModel {
 public:
  SegmentModel(const FitContext* context, std::size_t start)
      : context_(context), start_(start), spool_cache_(std::make_unique<SpoolCache>()) {}
  /// Ceres' dynamic functor: parameters[0] is theta, parameters[1] is z; residuals are
  /// L * outputs. False (the step is rejected) for parameters the plant refuses or a
  /// prediction that leaves the finite.
  bool operator()(double const* const* parameters, double* residuals) const;
  [[nodiscard]] std::size_t start() const noexcept { return start_; }
  [[nodiscard]] std::size_t residual_count() const noexcept {
    return context_->compared_rows() * context_->weights.count();
  }
  /// The predicted outputs (position, pressure1, pressure2 as measured: offsets included) of
  /// the segment, row by row; empty when the prediction fails.
  [[nodiscard]] std::vector<double> predict(std::span<const double> theta,
                                            std::span<const double> z) const;

 private:
  /// The spool's state at the segment's start (warm_spool) for the valve it was last computed
  /// for: a finite difference perturbs one coordinate at a time, and only the valve's change the
  /// spool's warm-up (4 of the 17 evaluations of a rig A Jacobian), so the others reuse it. Ceres
  /// evaluates one residual block on one thread at a time; the mutex makes that no assumption.
  struct SpoolCache {
    std::mutex mutex;
    bool valid = false;
    std::array<double, 5> key{};  ///< travel, control voltage, frequency, damping, sub-steps
    std::array<double, 2> spool{};
  };
  [[nodiscard]] std::array<double, 2> warmed_spool(const sim::Simulator& simulator) const;

  const FitContext* context_;
  std::size_t start_;
  std::unique_ptr<SpoolCache> spool_cache_;
};

/// Periods of spool warm-up for `valve` (FitContext::spool_warmup): sixteen time constants of its
/// slowest mode (omega (zeta - sqrt(zeta^2 - 1)) when overdamped, zeta omega otherwise), at
/// least 10 and at most 1000 periods; 0 for the static valve.
[[nodiscard]] std::size_t spool_warmup_periods(const model::ValveParameters& valve,
                                               double control_period_s);

/// Sub-steps the second-order spool needs at `control_period_s`: its fastest eigenvalue,
/// omega (zeta + sqrt(zeta^2 - 1)) when overdamped, omega otherwise, times the step must stay
/// below `step_times_rate` (RK4 is stable up to 2.785 on the real axis; the fit keeps 1.5, so
/// that its iterates do not run into the stability limit, where the cost turns into a wall). The
/// simulator's adaptive rule counts only the pressures (issue 22 item 13): an overdamped spool
/// at 950 rad/s and zeta 3 has a pole at -5500 1/s, at the limit with the default two
/// sub-steps. 1 for the static valve.
[[nodiscard]] int spool_substeps(const model::ValveParameters& valve, double control_period_s,
                                 double step_times_rate);

/// The initial guess of a segment's state from the log: measured position and pressures
/// (offsets removed) at row `row`, the velocity from a local line fit, the spool at its steady
/// opening for the command.
[[nodiscard]] model::PlantState initial_state(const FitContext& context, std::size_t row,
                                              std::size_t instant);

}  // namespace hydrosteer::identify::detail
