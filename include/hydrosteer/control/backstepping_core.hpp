#pragma once
/// \file
/// What the two backstepping laws, ABC (abc.hpp) and ABSMC-DO (absmc_do.hpp), share, written
/// once: the gains with the same key and meaning in both, the nominal design model (eq. 8),
/// the state estimator and the opening of every update -- screen the inputs, estimate
/// x = [x1, x2, x3], form the backstepping errors of steps 1-2 (eqs. 10, 11, 16) -- and the
/// floored input gain g_n(x, sgn u) both laws divide by.

#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <string_view>
#include <tuple>

#include "hydrosteer/control/backstepping_errors.hpp"
#include "hydrosteer/control/measurement_predictor.hpp"
#include "hydrosteer/control/state_estimator.hpp"
#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {

/// Gains both laws read. k1 and k2 have no common default (each law's struct sets its own).
struct BacksteppingGains {
  double k1_per_s;  ///< step 1, a1 = -k1 e1 + yd' (eq. 11)
  double k2_per_s;  ///< step 2, a2 = -k2 e2 - e1 + a1' (eq. 16)
  double min_radicand_fraction = 0.05;  ///< floor of (p_s - sgn(u) p_L) / p_s in g_n
  double differentiator_lipschitz_m_per_s2 = 10.0;
  double observer_bandwidth_rad_per_s = 400.0;
  double output_limit_V = 10.0;
  StateAcquisition state_acquisition = StateAcquisition::kObserver;
  // The shared measurement predictor (measurement_predictor.hpp); off by default.
  int predictor_sample_age_periods = 0;              ///< L, periods
  double predictor_latency_s = 0.0;                  ///< D_a, s
  double predictor_spool_bandwidth_rad_per_s = 0.0;  ///< 0: static valve model
};

class BacksteppingCore {
 public:
  /// Builds the design model from `nominal` and the estimator; throws std::invalid_argument
  /// (from the estimator) for a non-positive period or Lipschitz constant.
  BacksteppingCore(const BacksteppingGains& gains, const model::PlantParameters& nominal,
                   double control_period_s, const MeasurementRange& range);

  /// Throws std::invalid_argument("<law>: the nominal plant has no positive input gain") when
  /// the design model cannot be inverted.
  void require_invertible_design_model(std::string_view law) const;

  /// Back to the initial state: estimator unprimed, last command 0 V. The dropped-sample
  /// count is kept (a controller's reset() clears it with reset_dropped_samples(); its
  /// non-finite-computation restart does not).
  void reset() noexcept {
    estimator_.reset();
    predictor_.reset();
    last_command_ = {};
  }

  /// The measurement predictor around the law's update: `predict` before it (the position
  /// carried to t_k + D_a, the reference previewed), `record` after it with the command sent.
  void predict(Measurement& m, ReferenceSample& r) const noexcept { predictor_.predict(m, r); }
  void record(double command_V, const ReferenceSample& r) noexcept {
    predictor_.record(command_V, r);
  }
  /// The predictor's memory (MeasurementPredictor::kStateSize values).
  void read_predictor_state(std::span<double> out) const noexcept { predictor_.read_state(out); }
  void write_predictor_state(std::span<const double> in) noexcept { predictor_.write_state(in); }
  void reset_dropped_samples() noexcept { dropped_samples_ = 0; }

  /// The estimator's memory (StateEstimator::state, controller_state.hpp).
  [[nodiscard]] std::array<double, StateEstimator::kStateSize> estimator_state() const noexcept {
    return estimator_.state();
  }
  void set_estimator_state(const std::array<double, StateEstimator::kStateSize>& x) noexcept {
    estimator_.set_state(x);
  }

  /// The opening of update(): on kNone, `x` and `e` hold the estimate and the errors.
  struct Opening {
    Fault fault = Fault::kNone;
    StateEstimate x;
    BacksteppingErrors e;
    double load_pressure_Pa = 0.0;  ///< measured p1 - p2
  };
  /// Screens (measurement, reference) against the range. When the screen passes, advances
  /// the estimator with the sample and forms the errors with the current k1, k2. When it fails
  /// (a dropped sample: `fault` set, x and e unset), the estimator predicts through the period
  /// and the drop is counted; the law then returns `held(fault)`. Allocation-free.
  [[nodiscard]] Opening open(const Measurement& m, const ReferenceSample& r,
                             const BacksteppingGains& gains) noexcept;

  /// The command of a dropped sample: the last one remembered, with `fault`.
  [[nodiscard]] Command held(Fault fault) const noexcept {
    return held_command(last_command_, fault);
  }
  /// The law's command of a good sample, held by the next dropped one.
  void remember(const Command& command) noexcept { last_command_ = command; }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return dropped_samples_; }

  /// g_n(x, sgn u) with the radicand floored at `min_radicand_fraction` p_s.
  [[nodiscard]] double input_gain(double sign_u, double load_pressure_Pa,
                                  double min_radicand_fraction) const noexcept {
    return model_.input_gain_floored(sign_u, load_pressure_Pa, min_radicand_fraction);
  }

  /// True when `next` keeps what a gain replacement between updates cannot change: the state
  /// acquisition and its filter constants (the estimator is built from them) and the
  /// measurement predictor.
  [[nodiscard]] static bool same_estimator(const BacksteppingGains& current,
                                           const BacksteppingGains& next) noexcept {
    return next.state_acquisition == current.state_acquisition &&
           next.differentiator_lipschitz_m_per_s2 == current.differentiator_lipschitz_m_per_s2 &&
           next.observer_bandwidth_rad_per_s == current.observer_bandwidth_rad_per_s &&
           same_predictor(current, next);
  }

  [[nodiscard]] const model::DesignModel& design_model() const noexcept { return model_; }
  [[nodiscard]] double period_s() const noexcept { return period_s_; }

 private:
  model::DesignModel model_;
  double period_s_;
  MeasurementRange range_;
  StateEstimator estimator_;
  MeasurementPredictor predictor_;
  Command last_command_{};
  std::int64_t dropped_samples_ = 0;
};

}  // namespace hydrosteer::control

namespace hydrosteer {

/// The rows of BacksteppingGains, written once for every law that derives from it (ABC,
/// ABSMC-DO). A law's Describe<> splices the three groups into its own table where their keys
/// stand in its files and docs: `feedback` first, `estimation` after the law's own reals,
/// `acquisition` among its choices (std::tuple_cat; keys_unique refuses a group spliced twice).
/// The docs are ABSMC-DO's, whose tables had them first; g0 is the nominal input gain g_n of the
/// design model (eq. 8) that both laws divide by (BacksteppingCore::input_gain).
template <class S>
  requires std::derived_from<S, control::BacksteppingGains>
struct BacksteppingRows {
  static constexpr auto feedback = std::tuple{
      HYDROSTEER_FIELD(k1_per_s, "1/s", kPositive, "Backstepping gain k1 (eq. 11)."),
      HYDROSTEER_FIELD(k2_per_s, "1/s", kPositive, "Backstepping gain k2 (eq. 16)."),
  };
  static constexpr auto estimation = std::tuple{
      HYDROSTEER_FIELD(min_radicand_fraction, "1", {0.0, 1.0, true, false},
                       "Floor of (p_s - sgn(u) p_L) / p_s in g0, keeps 1/g0 finite."),
      HYDROSTEER_FIELD(differentiator_lipschitz_m_per_s2, "m/s^2", kPositive,
                       "Lipschitz constant L of the robust differentiator: a bound on |x1'' - "
                       "w|, where w is the force-balance acceleration in 'aided_differentiator' "
                       "mode and 0 in 'differentiator' mode."),
      HYDROSTEER_FIELD(observer_bandwidth_rad_per_s, "rad/s", kPositive,
                       "Bandwidth omega of the kinematic observer ('observer' mode): its three "
                       "poles sit at exp(-omega T)."),
      HYDROSTEER_FIELD(output_limit_V, "V", kPositive, "Command limit |u| <= output_limit_V."),
  };
  static constexpr auto acquisition = std::tuple{
      HYDROSTEER_FIELD(state_acquisition, control::kStateAcquisitionNames,
                       "How x2 (velocity) and x3 (acceleration) are obtained from position and "
                       "the two pressures: 'observer' (default: kinematic observer driven by the "
                       "force-balance acceleration, with a bias state), 'aided_differentiator' "
                       "(robust exact differentiator on position with the force-balance "
                       "acceleration as its known drift), 'differentiator' (differentiator on "
                       "position alone); x3 from the force balance in all three; or 'ideal' "
                       "(simulation truth, for studies)."),
  };
};

}  // namespace hydrosteer
