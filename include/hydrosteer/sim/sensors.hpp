#pragma once
/// \file
/// Sensors as on the paper's rig (Section 4.1) and the D/A output stage.
///
/// Position: MTS magnetostrictive sensor, 0.1 mm accuracy, 500 mm range. Pressures: two
/// 0-20 MPa transducers, +-0.5 % of full scale. All pass a 16-bit A/D. The command leaves through
/// a 12-bit D/A (PCI-6126 class) with saturation. Each effect can be switched off (ideal).
/// Sampling order inside `sample` (per channel, unless `ideal`):
///   truth + offset (the transducer's bias) -> delay -> noise -> low-pass -> clamp to the A/D
///   range and quantisation.
/// The offset comes first because it belongs to the transducer: the A/D sees the biased
/// reading, so a bias can push a reading into the range's clamp.
///
/// Delays of any length (docs/model.md, "Sensor and actuator latency"). A channel's delay is
/// D = delay_samples T + delay_s = m T + phi T with m whole periods and 0 <= phi < 1. The whole
/// periods are a ring of past samples (as for delay_samples alone); the fraction needs the
/// truth between two control instants, which only the integration sees: the Simulator records
/// the plant state at t_{k+1} - phi T while it integrates [t_k, t_{k+1}] (RK4's cubic Hermite
/// dense output on the sub-step holding that instant, `record_tap`) and sample k + 1 reads that
/// value instead of the state at t_{k+1}. The actuator's delay (ActuatorDelayLine) switches the
/// held voltage inside the period. phi = 0 takes exactly the path of delay_samples alone.

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/parameter_limits.hpp"
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "hydrosteer/control/types.hpp"
#include "hydrosteer/model/plant_state.hpp"

namespace hydrosteer::sim {

/// One analogue channel: range, A/D, noise, delay and first-order low-pass.
struct ChannelParameters {
  double min_value = -0.25;           ///< lower end of the A/D range, SI unit of the channel
  double max_value = 0.25;            ///< upper end of the A/D range
  int adc_bits = 16;                  ///< 0 disables quantisation
  double noise_std = 0.0;             ///< white noise standard deviation, SI unit of the channel
  int delay_samples = 0;              ///< transport delay in control periods
  double lowpass_cutoff_Hz = 0.0;     ///< 0 disables the filter
  double offset = 0.0;                ///< bias added to the true value, SI unit of the channel
  /// Transport delay in seconds added to delay_samples periods; any fraction of a period.
  double delay_s = 0.0;
};

struct SensorParameters {
  bool ideal = false;  ///< true: every channel passes truth unchanged
  /// Position: +-0.25 m span of the 500 mm sensor, 16-bit A/D (7.6 um LSB); noise 0.03 mm
  /// (1 sigma), inside the sensor's 0.1 mm accuracy.
  ChannelParameters position{-0.25, 0.25, 16, 3.0e-5, 0, 0.0};
  /// Pressures: 0-20 MPa, 16-bit A/D; noise 0.5 % FS / 3 = 33 kPa (1 sigma).
  ChannelParameters pressure1{0.0, 20.0e6, 16, 3.3e4, 0, 0.0};
  ChannelParameters pressure2{0.0, 20.0e6, 16, 3.3e4, 0, 0.0};
  std::uint64_t seed = 1;
};

/// D/A converter and output range of the command.
struct ActuatorParameters {
  double min_voltage_V = -10.0;
  double max_voltage_V = 10.0;
  int dac_bits = 12;  ///< 0 disables quantisation
  /// Delay from the command's instant t_k to the valve, s (computation and D/A write time):
  /// the voltage computed at t_k reaches the valve at t_k + delay_s, inside a period when it
  /// is not a whole number of periods.
  double delay_s = 0.0;
};

/// Largest delay of a channel or of the actuator, in control periods (the rings are allocated
/// at construction).
inline constexpr int kMaxDelayPeriods = 10000;

/// A delay D >= 0 split into whole control periods and a fraction: D = (whole + fraction) T
/// with 0 <= fraction < 1. A fraction within 1e-9 of 0 or 1 (a D that is a whole number of
/// periods up to rounding, 3e-3 / 1e-3 = 2.9999999999999996) is snapped to the whole number,
/// so such a delay takes the whole-period path exactly.
struct DelaySplit {
  int whole_periods = 0;
  double fraction = 0.0;
};
/// Throws std::invalid_argument when D is negative, not finite or above kMaxDelayPeriods.
[[nodiscard]] DelaySplit split_delay(int delay_samples, double delay_s, double control_period_s);

/// The actuator's delay line: the commands of the last whole periods and the switch instant
/// of the held voltage inside the period. Configured once (allocates its ring); `push`
/// allocates nothing. For a delay (m + phi) T, the period [t_k, t_k+1) holds u_{k-m-1} on
/// [t_k, t_k + phi T) and u_{k-m} after; commands before t = 0 are 0 V (the plant rests).
class ActuatorDelayLine {
 public:
  ActuatorDelayLine(const ActuatorParameters& parameters, double control_period_s);

  /// What the valve sees over one period: `before` until `switch_offset_s` after t_k, then
  /// `after` (switch_offset_s = 0: `after` for the whole period).
  struct Held {
    double before_V = 0.0;
    double after_V = 0.0;
    double switch_offset_s = 0.0;
  };

  /// True when the delay is zero: the period holds the command of its own tick.
  [[nodiscard]] bool immediate() const noexcept { return ring_.empty(); }
  [[nodiscard]] const DelaySplit& split() const noexcept { return split_; }
  /// Enters u_k (the D/A output of tick k) and returns what the valve holds over [t_k, t_k+1).
  [[nodiscard]] Held push(double command_V) noexcept;
  void reset() noexcept;

  /// The commands still to reach the valve, oldest first (memory_size() of them): the line's
  /// state for the sampled-loop analysis.
  [[nodiscard]] std::size_t memory_size() const noexcept { return ring_.size(); }
  void read_memory(std::span<double> out) const noexcept;
  void write_memory(std::span<const double> in) noexcept;

 private:
  DelaySplit split_;
  double switch_offset_s_ = 0.0;
  std::vector<double> ring_;  // m + 1 entries when phi > 0, m otherwise: u_{k-size} .. u_{k-1}
  std::size_t head_ = 0;      // the oldest entry
};

/// Stateful sensor chain. `configure` (the constructor) allocates the delay lines; `sample`
/// allocates nothing and throws nothing.
class Sensors {
 public:
  explicit Sensors(const SensorParameters& parameters, double control_period_s);

  /// Re-seeds the noise and clears delay lines and filters (a replay starts from here).
  void reset() noexcept;

  /// Reads the sensors at time `t_s` for the true plant state; `true_acceleration` is filled
  /// into the measurement's truth fields for ideal-state studies.
  [[nodiscard]] control::Measurement sample(double t_s, const model::PlantState& state,
                                            double true_acceleration_m_per_s2) noexcept;

  [[nodiscard]] const SensorParameters& parameters() const noexcept { return parameters_; }

  /// Channels, in the order of `sample` and of the memory: position, pressure 1, pressure 2.
  static constexpr std::size_t kChannels = 3;
  /// Offset after t_k of the instant whose truth channel `c` reads at t_{k+1}: (1 - phi) T
  /// for a fractional delay phi, 0 when the channel has none (or the sensors are ideal).
  [[nodiscard]] double tap_offset_s(std::size_t channel) const noexcept;
  /// True when some channel has a fractional delay (the Simulator then records taps).
  [[nodiscard]] bool has_taps() const noexcept { return has_taps_; }
  /// The truth at channel `c`'s tap instant in the period just integrated (the plant state
  /// there; the channel takes its own entry). The next `sample` uses it instead of the state
  /// it is given. start() records the initial state: before t = 0 the plant rests there.
  void record_tap(std::size_t channel, const model::PlantState& state) noexcept;

  /// The chain's memory as a flat vector, for the sampled-loop analysis (analysis/
  /// sampled_loop.hpp), which perturbs it: per channel (position, pressure 1, pressure 2) the
  /// m values the next samples will return (m whole periods of delay), oldest first (channel
  /// unit, offset included), then the recorded tap (true value, no offset) when the channel's
  /// delay has a fraction, then the low-pass state when the channel has a filter. Ideal
  /// sensors: none. write_memory leaves the chain as after m good samples (line full, filter
  /// primed); both need spans of memory_size() entries (others are ignored).
  [[nodiscard]] std::size_t memory_size() const noexcept;
  void read_memory(std::span<double> out) const noexcept;
  void write_memory(std::span<const double> in) noexcept;

 private:
  struct Channel {
    ChannelParameters p;
    DelaySplit delay;
    std::vector<double> delay_line;  // ring buffer, size delay.whole_periods + 1
    std::size_t head = 0;
    double tap_offset_s = 0.0;  // (1 - phi) T; 0: no fractional delay
    double tap = 0.0;           // truth at the tap instant of the last period
    double filter_state = 0.0;
    bool filter_primed = false;
    double filter_alpha = 1.0;
  };
  double process(Channel& channel, double truth) noexcept;

  SensorParameters parameters_;
  std::array<Channel, kChannels> channels_;
  bool has_taps_ = false;
  std::mt19937_64 generator_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Quantises `value` to a `bits`-bit converter spanning [lo, hi]: 2^bits codes of LSB
/// (hi - lo) / 2^bits from lo upwards (mid-tread for a symmetric range: 0 is a code), clamped.
[[nodiscard]] double quantise(double value, double lo, double hi, int bits) noexcept;

/// D/A stage: saturation to the output range, then quantisation.
[[nodiscard]] double actuate(double command_V, const ActuatorParameters& p) noexcept;

}  // namespace hydrosteer::sim

// --- parameter tables (Describe<>): keys, units, bounds, docs; defaults are S{} --------------

namespace hydrosteer {

template <>
struct Describe<sim::ChannelParameters> {
  using S = sim::ChannelParameters;
  /// Finite, so that only a bounded distribution can be sampled on it; sim::validate also
  /// keeps |offset| within the channel's span.
  static constexpr Bounds kOffsetBounds{-1.0e8, 1.0e8};
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(min_value, "channel unit (m or Pa)", sim::limits::kReal,
                       "Lower end of the A/D range; readings clamp here."),
      HYDROSTEER_FIELD(max_value, "channel unit (m or Pa)", sim::limits::kReal,
                       "Upper end of the A/D range; must exceed min_value."),
      HYDROSTEER_FIELD(noise_std, "channel unit (m or Pa)", kNonNegative,
                       "Standard deviation of the seeded white measurement noise; 0 disables it."),
      HYDROSTEER_FIELD(lowpass_cutoff_Hz, "Hz", kNonNegative,
                       "Cut-off of the first-order low-pass after the noise; 0 disables it."),
      HYDROSTEER_FIELD(offset, "channel unit (m or Pa)", kOffsetBounds,
                       "Bias of the transducer, added to the true value before delay, noise, "
                       "low-pass and A/D (the rig's pressure transducers: within +-0.5 % FS); "
                       "|offset| <= max_value - min_value."),
      HYDROSTEER_FIELD(delay_s, "s", {0.0, 10.0},
                       "Transport delay in seconds, added to delay_samples: any fraction of a "
                       "period (the reading at t_k is the truth at t_k - delay_samples T - "
                       "delay_s, taken from the integration between two instants); at most "
                       "10000 periods in all."),
      HYDROSTEER_FIELD(adc_bits, "bit", 0, 32, "A/D resolution; 0 disables quantisation."),
      HYDROSTEER_FIELD(delay_samples, "1", 0, sim::kMaxDelayPeriods,
                       "Transport delay in whole control periods (delay_s adds to it)."),
  };
};

template <>
struct Describe<sim::SensorParameters> {
  using S = sim::SensorParameters;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(seed, "1", 0, sim::limits::kMaxSeed,
                       "Seed of the measurement-noise generator (same seed, same noise)."),
      HYDROSTEER_FIELD(ideal,
                       "true: every channel passes the true value unchanged (no range, A/D, "
                       "noise, delay)."),
  };
};

template <>
struct Describe<sim::ActuatorParameters> {
  using S = sim::ActuatorParameters;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(min_voltage_V, "V", {-100.0, 100.0},
                       "Lower end of the D/A output range (the command saturates here)."),
      HYDROSTEER_FIELD(max_voltage_V, "V", {-100.0, 100.0},
                       "Upper end of the D/A output range; must exceed min_voltage_V."),
      HYDROSTEER_FIELD(delay_s, "s", {0.0, 10.0},
                       "Delay from the command's instant to the valve (computation, D/A write): "
                       "the voltage computed at t_k is applied from t_k + delay_s, switching "
                       "inside the period when that is not a whole number of periods; at most "
                       "10000 periods."),
      HYDROSTEER_FIELD(dac_bits, "bit", 0, 32,
                       "D/A resolution (12-bit PCI-6126 class on the rig); 0 disables "
                       "quantisation."),
  };
};

}  // namespace hydrosteer
