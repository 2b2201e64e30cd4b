#include "hydrosteer/sim/sensors.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>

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
    if (p.delay_samples < 0 || p.delay_samples > 10000) {
      throw std::invalid_argument("delay_samples must be in [0, 10000]");
    }
    if (!(p.lowpass_cutoff_Hz >= 0.0)) throw std::invalid_argument("lowpass_cutoff_Hz must be >= 0");
    if (!std::isfinite(p.offset)) throw std::invalid_argument("sensor offset must be finite");
    Channel& c = channels_[i];
    c.p = p;
    c.delay_line.assign(static_cast<std::size_t>(p.delay_samples) + 1, 0.0);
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
    for (double& v : c.delay_line) v = std::numeric_limits<double>::quiet_NaN();
  }
}

std::size_t Sensors::memory_size() const noexcept {
  if (parameters_.ideal) return 0;
  std::size_t n = 0;
  for (const Channel& c : channels_) n += (c.delay_line.size() - 1) + (c.filter_alpha < 1.0 ? 1 : 0);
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
    if (c.filter_alpha < 1.0) out[i++] = c.filter_state;
  }
}

void Sensors::write_memory(std::span<const double> in) noexcept {
  if (in.size() != memory_size() || parameters_.ideal) return;
  std::size_t i = 0;
  for (Channel& c : channels_) {
    const std::size_t n = c.delay_line.size();
    for (std::size_t j = 1; j < n; ++j) c.delay_line[(c.head + j) % n] = in[i++];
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
  m.position_m = process(channels_[0], state.position());
  m.pressure1_Pa = process(channels_[1], state.pressure1());
  m.pressure2_Pa = process(channels_[2], state.pressure2());
  return m;
}

}  // namespace hydrosteer::sim
