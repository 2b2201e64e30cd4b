#pragma once
/// \file
/// Parameter estimation from one rig log (docs/identification.md): a multiple-shooting
/// prediction-error fit. The log is cut into segments of `[identify] segment_s`; each segment's
/// plant state at its start (position, velocity, both pressures, spool position and velocity)
/// is a parameter of its own, started from the measured position and pressures, and the plant
/// (the simulator's own step, sim::Simulator::advance_plant) is driven from it by the log's
/// command through the D/A stage. The residuals are the measured position and pressures minus
/// the predicted ones (sensor offsets and the I/O latency in the output map), each divided by
/// its sensor's noise (noise_std and the A/D's quantisation from the rig file's [sensors]):
/// a weighted least-squares problem that Ceres Solver's Levenberg-Marquardt solves with the
/// segment states eliminated by a Schur complement. No segment integrates for longer than
/// segment_s, so the plant's integrators (position from flow) cannot drift the fit away, as a
/// free run driven by the command would.
///
/// The latency (any fraction of a period) is one of the least-squares parameters: a predicted
/// measurement reads the segment's trajectory that long before its row (a cubic Hermite
/// between the instants, on the states and the plant's rates there).
///
/// Uncertainty: the Gauss-Newton (Fisher) covariance of the free parameters with the segment
/// states marginalised (Schur complement per segment), scaled by the residual variance factor,
/// a 95 % interval per parameter (in log coordinates for a parameter bounded away from zero),
/// the correlation matrix, and profile-likelihood checks of two parameters' intervals (the
/// latency's and the most correlated parameter's).
/// Identifiability findings (warnings): parameters the data cannot separate (a near-null
/// direction of the information matrix; two log-scaled parameters moving together enter only
/// as their ratio), parameters at a bound, parameters the log determines poorly, a spool above
/// the excitation's bandwidth.

#include <cstdint>
#include <string>
#include <vector>

#include "hydrosteer/identify/replay.hpp"
#include "hydrosteer/sim/experiment_log.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::identify {

using sim::ExperimentLog;

struct EstimatorSettings {
  int threads = 2;          ///< Ceres' threads (the machine's 2 cores)
  int max_iterations = 60;  ///< Levenberg-Marquardt iterations per latency tried
  /// Check one parameter's Fisher interval by its likelihood profile (two extra fits).
  bool profile_check = true;
};

struct ParameterEstimate {
  std::string key;
  std::string unit;
  std::string what;          ///< "moving mass", ...
  double start = 0.0;        ///< the rig file's value, where the fit started
  double estimate = 0.0;
  double standard_error = 0.0;  ///< Fisher, in the key's unit (linearised at the estimate)
  double lower95 = 0.0;      ///< 95 % interval
  double upper95 = 0.0;
  double lower_bound = 0.0;  ///< the search interval
  double upper_bound = 0.0;
  bool at_bound = false;     ///< the estimate sits on a bound (its interval is not a Fisher one)
  bool logarithmic = false;  ///< estimated as log(value): interval asymmetric, never below 0
};

/// What the data can and cannot tell.
struct Finding {
  std::string kind;  ///< "inseparable", "at_bound", "poorly_determined", "excitation", "latency"
  std::vector<std::string> keys;
  std::string message;
};

/// A profile-likelihood check of one parameter's Fisher interval: the fit redone with that
/// parameter held at each end of its interval; for a quadratic cost both rises are 3.84
/// (chi-square, 1 degree of freedom, 95 %).
struct ProfileCheck {
  std::string key;
  double lower = 0.0;
  double upper = 0.0;
  double rise_at_lower = 0.0;  ///< (cost(lower) - cost_min) / (s^2 / 2)
  double rise_at_upper = 0.0;
  bool consistent = false;     ///< both rises within [2, 6]
};

struct IdentificationResult {
  std::vector<ParameterEstimate> parameters;
  /// correlation[i][j] between parameters i and j (1 on the diagonal; 0 for one at a bound).
  std::vector<std::vector<double>> correlation;
  std::vector<Finding> findings;
  std::vector<ProfileCheck> profile_checks;
  double cost = 0.0;                      ///< 1/2 sum of squared normalised residuals
  double residual_variance_factor = 1.0;  ///< s^2: 2 cost / (residuals - unknowns)
  std::int64_t residuals = 0;
  std::int64_t segments = 0;
  std::int64_t segment_samples = 0;
  std::int64_t iterations = 0;            ///< Levenberg-Marquardt iterations, all fits
  double seconds = 0.0;
  std::string termination;                ///< Ceres' final report line
  /// Rms of the normalised residuals per output (position, pressure1, pressure2): about 1
  /// when the model explains the data down to the sensor noise.
  std::vector<double> normalised_rms;
  sim::Scenario identified;               ///< the rig scenario with the estimates in place
};

/// Estimates `rig.identify->free` from `log`. Throws std::invalid_argument for what the
/// scenario or the log cannot support (no [identify] table, a log shorter than two segments).
[[nodiscard]] IdentificationResult estimate(const sim::Scenario& rig, const ExperimentLog& log,
                                            const EstimatorSettings& settings = {});

}  // namespace hydrosteer::identify
