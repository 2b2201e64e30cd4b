#include "hydrosteer/rt/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hydrosteer/rt/clock.hpp"

namespace hydrosteer::rt {

namespace {
constexpr std::array<std::string_view, kFaultReasonCount> kReasonNames{
    "sensor_non_finite", "sensor_out_of_range", "sensor_stuck",
    "sensor_rate",       "link_loss",           "backend",
    "overrun",           "controller",          "position_envelope",
    "velocity",          "chamber_pressure",    "supply_pressure",
    "link_integrity"};

bool finite(double x) noexcept { return control::is_finite(x); }
}  // namespace

std::string_view reason_name(std::uint32_t reason_bit) noexcept {
  for (int i = 0; i < kFaultReasonCount; ++i) {
    if (reason_bit & (1u << i)) return kReasonNames[static_cast<std::size_t>(i)];
  }
  return "none";
}

std::string_view state_name(SupervisorState state) noexcept {
  switch (state) {
    case SupervisorState::kRunning: return "running";
    case SupervisorState::kRamping: return "ramping_to_safe";
    case SupervisorState::kSafe: return "safe";
  }
  return "unknown";
}

double default_envelope_margin_m(double stroke_m) noexcept {
  return std::min(SupervisorSettings{}.envelope_margin_m,
                  kDefaultEnvelopeMarginShare * 0.5 * stroke_m);
}

Supervisor::Supervisor(const SupervisorSettings& settings, const SupervisorPlant& plant,
                       double period_s, double safe_voltage_V)
    : settings_(settings), plant_(plant), period_s_(period_s), safe_V_(safe_voltage_V),
      envelope_m_(0.5 * plant.stroke_m - settings.envelope_margin_m), output_V_(safe_voltage_V) {
  if (!(period_s > 0.0)) throw std::invalid_argument("supervisor: period must be > 0 s");
  if (settings.velocity_window_ticks < 1 || settings.velocity_window_ticks > kMaxWindow) {
    throw std::invalid_argument("supervisor.velocity_window_ticks must lie in [1, 1000]");
  }
  if (!(envelope_m_ > 0.0)) {
    throw std::invalid_argument(
        "supervisor.envelope_margin_m must be smaller than half the stroke (the envelope would "
        "be empty)");
  }
}

std::uint32_t Supervisor::violations(const SupervisorInput& in) noexcept {
  std::uint32_t found = kReasonNone;
  const ReadResult& r = *in.read;
  const control::Measurement& m = r.measurement;
  if (r.flags & (kDeviceError | kPlantStopped)) found |= kReasonBackend;
  if (in.write_flags & (kWriteFailed | kDeviceError)) found |= kReasonBackend;
  if ((r.flags & kLinkLost) || static_cast<int>(r.stale_ticks) > settings_.max_stale_ticks) {
    found |= kReasonLinkLoss;
  }
  if ((r.flags & kMeasurementStale) != 0 || r.stale_ticks > 0) ++stale_samples_;
  if (r.flags & kPacketRejected) {
    ++rejected_ticks_;
    if (settings_.rejected_packets_to_latch > 0 &&
        rejected_ticks_ >= settings_.rejected_packets_to_latch) {
      found |= kReasonLinkIntegrity;
    }
  }
  if (static_cast<double>(in.lateness_ns) >
      settings_.max_stall_s * static_cast<double>(kNanosecondsPerSecond)) {
    found |= kReasonOverrun;
  }
  const auto controller_fault = static_cast<control::Fault>(in.controller_fault);
  const bool dropped_by_controller = control::is_dropped_sample(controller_fault);
  if (in.controller_fault != 0 && !dropped_by_controller) found |= kReasonController;

  // A bad sample: the controller held its command and predicted through it. Ride through up
  // to max_bad_samples in a row; the sample itself carries no information for the checks
  // below (nor for their history).
  const std::array<double, 3> value{m.position_m, m.pressure1_Pa, m.pressure2_Pa};
  std::uint32_t bad = kReasonNone;
  for (std::size_t c = 0; c < 3; ++c) {
    if (!finite(value[c])) {
      bad |= kReasonSensorNonFinite;
    } else if (value[c] < plant_.channel_min[c] || value[c] > plant_.channel_max[c]) {
      bad |= kReasonSensorOutOfRange;
    }
  }
  if (bad == kReasonNone && dropped_by_controller) bad = kReasonController;
  if (bad != kReasonNone) {
    ++bad_samples_;
    ++consecutive_bad_;
    if (consecutive_bad_ > settings_.max_bad_samples) found |= bad;
    return found;
  }
  consecutive_bad_ = 0;

  if (std::abs(m.position_m) > envelope_m_) found |= kReasonPositionEnvelope;
  const double ps = plant_.supply_pressure_Pa;
  if (settings_.max_chamber_pressure_fraction > 0.0 &&
      std::max(m.pressure1_Pa, m.pressure2_Pa) > settings_.max_chamber_pressure_fraction * ps) {
    found |= kReasonChamberPressure;
  }
  if (settings_.min_pressure_sum_fraction > 0.0 &&
      m.pressure1_Pa + m.pressure2_Pa < settings_.min_pressure_sum_fraction * ps) {
    found |= kReasonSupplyPressure;
  }

  // History-based checks use fresh samples only (a held sample is not new information).
  const bool fresh = (r.flags & kMeasurementStale) == 0 && r.stale_ticks == 0;
  if (!fresh) return found;
  if (primed_) {
    if (settings_.max_position_rate_m_per_s > 0.0 &&
        std::abs(m.position_m - last_value_[0]) > settings_.max_position_rate_m_per_s * period_s_) {
      found |= kReasonSensorRate;
    }
    // The position must move while the valve is open; an unchanged reading is counted only
    // then (and starts afresh whenever the reading changes).
    if (value[0] != last_value_[0]) {
      unchanged_[0] = 0;
    } else if (std::abs(in.command_V) >= settings_.stuck_min_command_V) {
      ++unchanged_[0];
    }
    if (settings_.stuck_ticks > 0 && unchanged_[0] >= settings_.stuck_ticks) {
      found |= kReasonSensorStuck;
    }
  }
  last_value_ = value;
  primed_ = true;

  const int window = settings_.velocity_window_ticks;
  position_history_[static_cast<std::size_t>(history_head_)] = m.position_m;
  const int size = kMaxWindow + 1;
  if (history_count_ >= window && settings_.max_velocity_m_per_s > 0.0) {
    const int oldest = (history_head_ - window + size) % size;
    const double velocity =
        (m.position_m - position_history_[static_cast<std::size_t>(oldest)]) /
        (static_cast<double>(window) * period_s_);
    if (std::abs(velocity) > settings_.max_velocity_m_per_s) found |= kReasonVelocity;
  }
  history_head_ = (history_head_ + 1) % size;
  history_count_ = std::min(history_count_ + 1, size);
  return found;
}

void Supervisor::latch(std::int64_t tick, std::uint32_t reason) noexcept {
  reasons_ |= reason;
  if (state_ != SupervisorState::kRunning) return;
  first_reason_ = reason & (~reason + 1);  // lowest set bit: one reason names the fault
  fault_tick_ = tick;
  state_ = settings_.safe_ramp_V_per_s > 0.0 ? SupervisorState::kRamping : SupervisorState::kSafe;
}

void Supervisor::clear() noexcept {
  state_ = SupervisorState::kRunning;
  first_reason_ = kReasonNone;
  reasons_ = kReasonNone;
  fault_tick_ = -1;
  unchanged_ = {};
  primed_ = false;
  history_count_ = 0;
  history_head_ = 0;
  rejected_ticks_ = 0;
  bad_samples_ = 0;
  stale_samples_ = 0;
  consecutive_bad_ = 0;
}

double Supervisor::check(const SupervisorInput& input) noexcept {
  const std::uint32_t found = violations(input);
  if (found != kReasonNone) latch(input.tick, found);
  switch (state_) {
    case SupervisorState::kRunning:
      output_V_ = finite(input.command_V) ? input.command_V : safe_V_;
      break;
    case SupervisorState::kRamping: {
      const double step = settings_.safe_ramp_V_per_s * period_s_;
      const double delta = safe_V_ - output_V_;
      if (std::abs(delta) <= step) {
        output_V_ = safe_V_;
        state_ = SupervisorState::kSafe;
      } else {
        output_V_ += delta > 0.0 ? step : -step;
      }
      break;
    }
    case SupervisorState::kSafe:
      output_V_ = safe_V_;
      break;
  }
  return output_V_;
}

}  // namespace hydrosteer::rt
