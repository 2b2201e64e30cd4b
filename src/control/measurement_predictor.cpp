#include "hydrosteer/control/measurement_predictor.hpp"

#include <fmt/format.h>

#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

namespace {
CommandPathSettings path_settings(const PredictorSettings& s) {
  return {s.spool_bandwidth_rad_per_s, s.spool_damping_ratio, s.sample_age_periods,
          s.actuator_latency_s};
}
}  // namespace

std::vector<FieldError> validate(const PredictorSettings& settings, double control_period_s) {
  std::vector<FieldError> errors;
  if (control_period_s > 0.0) {
    const double periods =
        settings.sample_age_periods + settings.actuator_latency_s / control_period_s;
    if (!(periods < CommandPath::kMaxHistory - 1 + 1.0e-9)) {
      errors.push_back({"predictor_latency_s", settings.actuator_latency_s,
                        fmt::format("predictor_sample_age_periods + predictor_latency_s / T = "
                                    "{:g} periods at T = {:g} s; the command history holds {}",
                                    periods, control_period_s, CommandPath::kMaxHistory - 1)});
    }
  }
  return errors;
}

MeasurementPredictor::MeasurementPredictor(const PredictorSettings& settings,
                                           const model::PlantParameters& nominal,
                                           double control_period_s)
    : active_(settings.active()),
      // Built only when on: an inactive predictor asks nothing of the design plant, so the
      // law's own check of it (for example ABSMC-DO's g_n) is the one the user reads.
      flow_(active_ ? std::optional<FlowSource>(std::in_place, nominal, 0.05) : std::nullopt),
      path_(path_settings(settings), control_period_s) {}

void MeasurementPredictor::predict(Measurement& m, ReferenceSample& r) const noexcept {
  if (!active_) return;
  double displacement = 0.0;
  CommandPath::Spool spool = spool_;
  const auto add = [&](const CommandPath::Motion& motion) {
    const double q = motion.integral_V_s;
    displacement += flow_->velocity_gain(sign(q), r) * q;
    spool = motion.end;
  };
  // The command of t_k is not known yet: the horizon needs the history only when it has a
  // latency (active), so now_V is never read for a whole period; 0 stands in.
  for (int p = 0; p < path_.whole_periods(); ++p) {
    add(path_.period(spool, path_.before_voltage(p, 0.0), path_.after_voltage(p, 0.0)));
  }
  if (path_.head_s() > 0.0)
    add(path_.head(spool, path_.before_voltage(path_.whole_periods(), 0.0)));
  m.position_m += displacement;
  r = preview(r, path_.preview_s());
}

void MeasurementPredictor::record(double command_V, const ReferenceSample&) noexcept {
  if (!active_) return;
  spool_ =
      path_.period(spool_, path_.before_voltage(0, command_V), path_.after_voltage(0, command_V))
          .end;
  path_.push(command_V);
}

void MeasurementPredictor::reset() noexcept {
  spool_ = {};
  path_.reset();
}

void MeasurementPredictor::read_state(std::span<double> out) const noexcept {
  if (out.size() != kStateSize) return;
  out[0] = spool_.position_V;
  out[1] = spool_.rate_V_per_s;
  const auto& h = path_.history();
  for (std::size_t j = 0; j < h.size(); ++j) out[2 + j] = h[j];
}

void MeasurementPredictor::write_state(std::span<const double> in) noexcept {
  if (in.size() != kStateSize) return;
  spool_ = {in[0], in[1]};
  std::array<double, CommandPath::kMaxHistory> h{};
  for (std::size_t j = 0; j < h.size(); ++j) h[j] = in[2 + j];
  path_.set_history(h);
}

}  // namespace hydrosteer::control
