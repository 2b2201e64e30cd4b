#include "hydrosteer/sim/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hydrosteer::sim {

namespace {

/// 2^bits, exactly (as std::ldexp(1.0, bits)); a shift for the converter widths that occur, so
/// the A/D and D/A of every tick (four per tick) call no libm function for it.
double two_to_the(int bits) noexcept {
  return bits < 63 ? static_cast<double>(std::uint64_t{1} << bits) : std::ldexp(1.0, bits);
}

/// std::round(y) (halves away from zero), bit for bit, inline for 0 < y < 2^52, where the
/// integer part fits an int64 and y minus it is exact; std::round itself otherwise (zero with
/// its sign, NaN, huge values, negatives).
double round_half_away(double y) noexcept {
  constexpr double kAllIntegersFrom = 4503599627370496.0;  // 2^52
  if (!(y > 0.0) || !(y < kAllIntegersFrom)) return std::round(y);
  const double whole = static_cast<double>(static_cast<std::int64_t>(y));
  return y - whole >= 0.5 ? whole + 1.0 : whole;
}

}  // namespace

double quantise(double value, double lo, double hi, int bits) noexcept {
  if (value < lo) value = lo;
  if (value > hi) value = hi;
  if (bits <= 0) return value;
  // A converter of n bits has 2^n codes; code c stands for lo + c * LSB with LSB = span / 2^n
  // (so the bipolar midpoint, 0 V on a +-10 V D/A, is code 2^(n-1) exactly, and the top code is
  // one LSB below hi).
  const double codes = two_to_the(bits);
  const double lsb = (hi - lo) / codes;
  double code = round_half_away((value - lo) / lsb);
  if (code > codes - 1.0) code = codes - 1.0;
  return lo + code * lsb;
}

double actuate(double command_V, const ActuatorParameters& p) noexcept {
  if (!(command_V == command_V)) command_V = 0.0;
  return quantise(command_V, p.min_voltage_V, p.max_voltage_V, p.dac_bits);
}

DelaySplit split_delay(int delay_samples, double delay_s, double control_period_s) {
  if (delay_samples < 0 || !(delay_s >= 0.0) || !std::isfinite(delay_s)) {
    throw std::invalid_argument("a delay must be finite and >= 0");
  }
  if (delay_s == 0.0) return DelaySplit{delay_samples, 0.0};
  const double periods = static_cast<double>(delay_samples) + delay_s / control_period_s;
  if (!(periods <= static_cast<double>(kMaxDelayPeriods))) {
    throw std::invalid_argument("a delay must not exceed " + std::to_string(kMaxDelayPeriods) +
                                " control periods");
  }
  // Whole periods up to rounding are whole (3e-3 / 1e-3 = 2.9999999999999996).
  constexpr double kWholeTolerance = 1.0e-9;
  const double nearest = std::round(periods);
  DelaySplit split;
  if (std::abs(periods - nearest) <= kWholeTolerance) {
    split.whole_periods = static_cast<int>(nearest);
  } else {
    split.whole_periods = static_cast<int>(std::floor(periods));
    split.fraction = periods - static_cast<double>(split.whole_periods);
  }
  return split;
}

ActuatorDelayLine::ActuatorDelayLine(const ActuatorParameters& parameters, double control_period_s)
    : split_(split_delay(0, parameters.delay_s, control_period_s)) {
  const auto whole = static_cast<std::size_t>(split_.whole_periods);
  ring_.assign(split_.fraction > 0.0 ? whole + 1 : whole, 0.0);
  switch_offset_s_ = split_.fraction * control_period_s;
  reset();
}

void ActuatorDelayLine::reset() noexcept {
  for (double& v : ring_) v = 0.0;
  head_ = 0;
}

ActuatorDelayLine::Held ActuatorDelayLine::push(double command_V) noexcept {
  if (ring_.empty()) return Held{command_V, command_V, 0.0};
  // The ring holds u_{k-n} .. u_{k-1} (n = its size), oldest at head_. Whole delay m: the
  // period holds u_{k-m}; with a fraction, u_{k-m-1} (n = m + 1) until the switch, then u_{k-m}.
  const std::size_t n = ring_.size();
  Held held;
  if (switch_offset_s_ > 0.0) {
    held.before_V = ring_[head_];
    held.after_V = n > 1 ? ring_[(head_ + 1) % n] : command_V;
    held.switch_offset_s = switch_offset_s_;
  } else {
    held.before_V = held.after_V = ring_[head_];
  }
  ring_[head_] = command_V;
  head_ = (head_ + 1) % n;
  return held;
}

void ActuatorDelayLine::read_memory(std::span<double> out) const noexcept {
  if (out.size() != ring_.size()) return;
  for (std::size_t j = 0; j < ring_.size(); ++j) out[j] = ring_[(head_ + j) % ring_.size()];
}

void ActuatorDelayLine::write_memory(std::span<const double> in) noexcept {
  if (in.size() != ring_.size()) return;
  for (std::size_t j = 0; j < ring_.size(); ++j) ring_[(head_ + j) % ring_.size()] = in[j];
}

Sensors::Sensors(const SensorParameters& parameters, double control_period_s)
    : parameters_(parameters) {
  if (!(control_period_s > 0.0)) throw std::invalid_argument("control period must be > 0 s");
  const std::array<const ChannelParameters*, 3> sources{&parameters.position, &parameters.pressure1,
                                                        &parameters.pressure2};
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    const ChannelParameters& p = *sources[i];
    if (!(p.max_value > p.min_value)) throw std::invalid_argument("sensor range must be non-empty");
    if (p.adc_bits < 0 || p.adc_bits > 32) throw std::invalid_argument("adc_bits must be in [0, 32]");
    if (!(p.noise_std >= 0.0)) throw std::invalid_argument("noise_std must be >= 0");
    if (p.delay_samples < 0 || p.delay_samples > kMaxDelayPeriods) {
      throw std::invalid_argument("delay_samples must be in [0, 10000]");
    }
    if (!(p.lowpass_cutoff_Hz >= 0.0)) throw std::invalid_argument("lowpass_cutoff_Hz must be >= 0");
    if (!std::isfinite(p.offset)) throw std::invalid_argument("sensor offset must be finite");
    Channel& c = channels_[i];
    c.p = p;
    c.delay = split_delay(p.delay_samples, p.delay_s, control_period_s);
    c.delay_line.assign(static_cast<std::size_t>(c.delay.whole_periods) + 1, 0.0);
    if (!parameters.ideal && c.delay.fraction > 0.0) {
      c.tap_offset_s = (1.0 - c.delay.fraction) * control_period_s;
      has_taps_ = true;
    }
    // Exact discretisation of a first-order low-pass at the control period.
    c.filter_alpha = p.lowpass_cutoff_Hz > 0.0
                         ? 1.0 - std::exp(-2.0 * std::numbers::pi * p.lowpass_cutoff_Hz *
                                          control_period_s)
                         : 1.0;
  }
  reset();
}

void Sensors::reset() noexcept {
  generator_.seed(parameters_.seed);
  normal_.reset();
  for (Channel& c : channels_) {
    c.head = 0;
    c.filter_primed = false;
    c.filter_state = 0.0;
    c.tap = std::numeric_limits<double>::quiet_NaN();
    for (double& v : c.delay_line) v = std::numeric_limits<double>::quiet_NaN();
  }
}

double Sensors::tap_offset_s(std::size_t channel) const noexcept {
  return channel < channels_.size() ? channels_[channel].tap_offset_s : 0.0;
}

namespace {
/// The plant state's entry a channel measures.
double channel_truth(std::size_t channel, const model::PlantState& state) noexcept {
  return channel == 0 ? state.position() : (channel == 1 ? state.pressure1() : state.pressure2());
}
}  // namespace

void Sensors::record_tap(std::size_t channel, const model::PlantState& state) noexcept {
  if (channel < channels_.size()) channels_[channel].tap = channel_truth(channel, state);
}

std::size_t Sensors::memory_size() const noexcept {
  if (parameters_.ideal) return 0;
  std::size_t n = 0;
  for (const Channel& c : channels_) {
    n += (c.delay_line.size() - 1) + (c.tap_offset_s > 0.0 ? 1 : 0) + (c.filter_alpha < 1.0 ? 1 : 0);
  }
  return n;
}

// After `process`, `head` is the slot the next sample overwrites (its value was just returned);
// the slots after it, in ring order, hold what the next delay_samples samples return.
void Sensors::read_memory(std::span<double> out) const noexcept {
  if (out.size() != memory_size() || parameters_.ideal) return;
  std::size_t i = 0;
  for (const Channel& c : channels_) {
    const std::size_t n = c.delay_line.size();
    for (std::size_t j = 1; j < n; ++j) out[i++] = c.delay_line[(c.head + j) % n];
    if (c.tap_offset_s > 0.0) out[i++] = c.tap;
    if (c.filter_alpha < 1.0) out[i++] = c.filter_state;
  }
}

void Sensors::write_memory(std::span<const double> in) noexcept {
  if (in.size() != memory_size() || parameters_.ideal) return;
  std::size_t i = 0;
  for (Channel& c : channels_) {
    const std::size_t n = c.delay_line.size();
    for (std::size_t j = 1; j < n; ++j) c.delay_line[(c.head + j) % n] = in[i++];
    if (c.tap_offset_s > 0.0) c.tap = in[i++];
    if (c.filter_alpha < 1.0) {
      c.filter_state = in[i++];
      c.filter_primed = true;
    }
  }
}

double Sensors::process(Channel& c, double truth) noexcept {
  // Delay: the line holds the last delay_samples + 1 values; before it fills, the oldest
  // available value (the first sample) is returned.
  const double biased = truth + c.p.offset;
  double value = biased;
  const std::size_t n = c.delay_line.size();
  if (n > 1) {
    c.delay_line[c.head] = biased;
    const std::size_t oldest = (c.head + 1) % n;
    value = c.delay_line[oldest] == c.delay_line[oldest] ? c.delay_line[oldest] : c.delay_line[0];
    c.head = oldest;
  }
  if (c.p.noise_std > 0.0) value += c.p.noise_std * normal_(generator_);
  if (c.filter_alpha < 1.0) {
    if (!c.filter_primed) {
      c.filter_state = value;
      c.filter_primed = true;
    }
    c.filter_state += c.filter_alpha * (value - c.filter_state);
    value = c.filter_state;
  }
  return quantise(value, c.p.min_value, c.p.max_value, c.p.adc_bits);
}

control::Measurement Sensors::sample(double t_s, const model::PlantState& state,
                                     double true_acceleration_m_per_s2) noexcept {
  control::Measurement m;
  m.time_s = t_s;
  m.true_velocity_m_per_s = state.velocity();
  m.true_acceleration_m_per_s2 = true_acceleration_m_per_s2;
  if (parameters_.ideal) {
    m.position_m = state.position();
    m.pressure1_Pa = state.pressure1();
    m.pressure2_Pa = state.pressure2();
    return m;
  }
  // A channel with a fractional delay reads the truth at its tap instant (recorded while the
  // last period was integrated; before that, by start(), the rest state), not the state now.
  const auto truth = [&state](const Channel& c, std::size_t i) noexcept {
    return c.tap_offset_s > 0.0 && c.tap == c.tap ? c.tap : channel_truth(i, state);
  };
  m.position_m = process(channels_[0], truth(channels_[0], 0));
  m.pressure1_Pa = process(channels_[1], truth(channels_[1], 1));
  m.pressure2_Pa = process(channels_[2], truth(channels_[2], 2));
  return m;
}

}  // namespace hydrosteer::sim
