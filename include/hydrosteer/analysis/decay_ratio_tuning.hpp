#pragma once
/// \file
/// Automated attenuation-curve (4:1 decay ratio) PID tuning on the simulated plant, the method
/// the paper used for its PID baseline (Section 4.1). Procedure:
///   1. close the loop with a proportional controller only and apply a position step;
///   2. search k_p until successive overshoots decay 4:1 (decay ratio B1/B2 = 4); record that
///      gain k_s and the oscillation period T_s (time between the two peaks);
///   3. set the PID by the attenuation-curve table for a 4:1 decay (proportional band
///      delta = 100%/k):  P: delta = delta_s;  PI: delta = 1.2 delta_s, T_i = 0.5 T_s;
///      PID: delta = 0.8 delta_s, T_i = 0.3 T_s, T_d = 0.1 T_s
///      i.e. K_p = 1.25 k_s, K_i = K_p / T_i, K_d = K_p T_d (docs/controllers.md cites it).
/// The search runs with ideal sensors by default (noise would fake or hide peaks), the rest of
/// the simulation settings as given.
///
/// Applicability: the method needs a P loop whose dominant poles turn oscillatory as k_p
/// rises. With the paper's static valve (eq. 3) the P loop is an integrator plus the lightly
/// damped hydraulic mode: the dominant pole stays real until the hydraulic mode goes unstable,
/// and no k_p gives a 4:1 decay (the search then reports converged = false). With the valve's spool dynamics
/// (Table 1: omega_sv = 150 rad/s, valve.dynamics = "second_order") it applies.

#include <span>

#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/model/parameters.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::analysis {

struct DecayRatioTuningOptions {
  double step_height_m = 0.005;          ///< P-loop step size (small: the valve must not saturate)
  double step_time_constant_s = 1.0e-4;  ///< smoothing of the step (SmoothStepReference)
  double duration_s = 0.5;               ///< length of each step response
  double target_decay_ratio = 4.0;
  double min_gain_V_per_m = 10.0;        ///< search bracket for k_p
  double max_gain_V_per_m = 1.0e5;
  double ratio_tolerance = 0.02;         ///< relative tolerance on the decay ratio
  /// Overshoots smaller than this fraction of the step are not peaks (D/A quantisation and the
  /// lightly damped hydraulic ringing leave micrometre wiggles around the final value).
  double min_overshoot_fraction = 0.005;
  int max_iterations = 60;
  bool ideal_sensors = true;
};

/// Oscillation of a step response around its final value.
struct StepOscillation {
  bool has_two_peaks = false;  ///< false: over-damped or one peak only (decay ratio "infinite")
  double first_overshoot_m = 0.0;   ///< B1 = y(t1) - y_final
  double second_overshoot_m = 0.0;  ///< B2 = y(t2) - y_final
  double decay_ratio = 0.0;         ///< B1 / B2 (meaningful if has_two_peaks)
  double period_s = 0.0;            ///< t2 - t1
};

/// Finds the first two overshoot peaks (local maxima more than `min_overshoot` above
/// `final_value`) of y(t) sampled at `period_s`.
[[nodiscard]] StepOscillation measure_oscillation(std::span<const double> y, double final_value,
                                                  double period_s, double min_overshoot);

/// Step response of the P loop with gain `gain_V_per_m`.
[[nodiscard]] StepOscillation proportional_step_oscillation(const model::PlantParameters& plant,
                                                            const sim::SimulationSettings& settings,
                                                            const DecayRatioTuningOptions& options,
                                                            double gain_V_per_m);

/// PID gains from the 4:1 attenuation-curve table.
[[nodiscard]] control::PidGains attenuation_curve_pid(double decay_gain_V_per_m,
                                                      double oscillation_period_s,
                                                      const control::PidGains& base = {});

struct DecayRatioTuningResult {
  bool converged = false;
  int iterations = 0;
  double decay_gain_V_per_m = 0.0;  ///< k_s: the P gain with a 4:1 decay
  double period_s = 0.0;            ///< T_s
  double decay_ratio = 0.0;         ///< achieved at k_s
  control::PidGains pid;            ///< from the table
};

/// Runs the search; throws std::invalid_argument on bad options, std::runtime_error if no
/// 4:1 gain lies in the bracket.
[[nodiscard]] DecayRatioTuningResult tune_pid_by_decay_ratio(
    const model::PlantParameters& plant, const sim::SimulationSettings& settings,
    const DecayRatioTuningOptions& options = {});

}  // namespace hydrosteer::analysis
