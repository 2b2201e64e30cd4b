#pragma once
/// \file
/// The measurement predictor any law can switch on: what the design model knows about the
/// loop's latency and the spool, offered to PID, ABC and ABSMC-DO as ARC-LESO uses it
/// (docs/controllers.md, "The shared measurement predictor"). Before the law's update the
/// position sample, L periods old, is carried to t_k + D_a, the instant the command about to
/// be computed reaches the valve, by the model displacement of the commands sent since (the
/// command path, control/command_path.hpp: a finite-horizon Smith prediction, so an
/// integrating plant's prediction cannot drift), and the reference is previewed by D_a; after
/// it, the command the law sent enters the history. The pressures are passed as measured.
/// Off (the default) it changes nothing.

#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <tuple>
#include <vector>

#include "hydrosteer/control/command_path.hpp"
#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::control {

/// Damping ratio of the predictor's spool model: the datasheet's bandwidth is what a design
/// knows, its damping is taken as the usual 0.7 (docs/experiments.md, "The realistic rig").
inline constexpr double kPredictorSpoolDamping = 0.7;

/// The predictor's settings, as each law's gains carry them (predictor_* keys).
struct PredictorSettings {
  int sample_age_periods = 0;              ///< L, the sensor side
  double actuator_latency_s = 0.0;         ///< D_a, the computation and D/A side
  double spool_bandwidth_rad_per_s = 0.0;  ///< the spool the model inverts; 0: static valve
  double spool_damping_ratio = 0.7;
  [[nodiscard]] bool active() const noexcept {
    return sample_age_periods > 0 || actuator_latency_s > 0.0;
  }
};

/// The docs of the predictor_* keys, shared by every law's table.
inline constexpr std::string_view kPredictorLatencyDoc =
    "Measurement predictor: the delay D_a from the command's instant to the valve; the "
    "position is predicted to t_k + D_a and the reference previewed by D_a (0 with "
    "predictor_sample_age_periods = 0: off).";
inline constexpr std::string_view kPredictorSpoolDoc =
    "Measurement predictor: the spool's natural frequency in its model (damping 0.7); 0: a "
    "static valve.";
inline constexpr std::string_view kPredictorSampleAgeDoc =
    "Measurement predictor: the age L of the position sample in periods (the sensor side of "
    "the latency).";

/// The settings from a law's gains (its predictor_* members).
template <class Gains>
[[nodiscard]] PredictorSettings predictor_settings(const Gains& g) noexcept {
  return {g.predictor_sample_age_periods, g.predictor_latency_s,
          g.predictor_spool_bandwidth_rad_per_s, kPredictorSpoolDamping};
}
/// True when two gains describe the same predictor (a law refuses to change it online: it
/// would change the model's discretisation and history).
template <class Gains>
[[nodiscard]] bool same_predictor(const Gains& a, const Gains& b) noexcept {
  return a.predictor_sample_age_periods == b.predictor_sample_age_periods &&
         a.predictor_latency_s == b.predictor_latency_s &&
         a.predictor_spool_bandwidth_rad_per_s == b.predictor_spool_bandwidth_rad_per_s;
}

class MeasurementPredictor {
 public:
  /// The predictor's memory in a law's state(): the spool model and the command history.
  static constexpr std::size_t kStateSize = 2 + CommandPath::kMaxHistory;

  /// Throws std::invalid_argument for a latency beyond the command history or, when active, a
  /// nominal plant without a velocity gain.
  MeasurementPredictor(const PredictorSettings& settings, const model::PlantParameters& nominal,
                       double control_period_s);

  [[nodiscard]] bool active() const noexcept { return active_; }
  /// Replaces m.position_m by the prediction at t_k + D_a and r by its preview (no-op when
  /// inactive). A non-finite sample stays non-finite, so the law's screen still refuses it.
  void predict(Measurement& m, ReferenceSample& r) const noexcept;
  /// The command sent at t_k (after the law's limit): advances the model from the sample's
  /// instant by one period and enters the history. `r` is the reference at t_k.
  void record(double command_V, const ReferenceSample& r) noexcept;
  void reset() noexcept;

  void read_state(std::span<double> out) const noexcept;
  void write_state(std::span<const double> in) noexcept;

 private:
  bool active_ = false;
  std::optional<FlowSource> flow_;  ///< engaged when active_
  CommandPath path_;
  CommandPath::Spool spool_;  ///< at the sample's instant
};

/// Every rule a law's predictor settings must satisfy at control period T: the horizon fits
/// the command history (L + floor(D_a / T) <= CommandPath::kMaxHistory - 1); keys are the
/// gains' predictor_* keys. Empty: valid.
[[nodiscard]] std::vector<FieldError> validate(const PredictorSettings& settings,
                                               double control_period_s);

}  // namespace hydrosteer::control

namespace hydrosteer {

/// The predictor_* rows, written once for every law whose gains carry them (PID, ABC,
/// ABSMC-DO): a law's Describe<> splices `rows` into its table with std::tuple_cat (ABSMC-DO
/// splices `model` and `sample_age` apart, where its reals and its integers stand).
template <class S>
struct PredictorRows {
  static constexpr auto model = std::tuple{
      HYDROSTEER_FIELD(predictor_latency_s, "s", {0.0, 0.1}, control::kPredictorLatencyDoc),
      HYDROSTEER_FIELD(predictor_spool_bandwidth_rad_per_s, "rad/s", kNonNegative,
                       control::kPredictorSpoolDoc),
  };
  static constexpr auto sample_age = std::tuple{
      HYDROSTEER_FIELD(predictor_sample_age_periods, "1", 0, 7, control::kPredictorSampleAgeDoc),
  };
  static constexpr auto rows = std::tuple_cat(model, sample_age);
};

}  // namespace hydrosteer
