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

  /// The chain's memory as a flat vector, for the sampled-loop analysis (analysis/
  /// sampled_loop.hpp), which perturbs it: per channel (position, pressure 1, pressure 2) the
  /// delay_samples values the next samples will return, oldest first (channel unit, offset
  /// included), then the low-pass state when the channel has a filter. Ideal sensors: none.
  /// write_memory leaves the chain as after delay_samples good samples (line full, filter
  /// primed); both need spans of memory_size() entries (others are ignored).
  [[nodiscard]] std::size_t memory_size() const noexcept;
  void read_memory(std::span<double> out) const noexcept;
  void write_memory(std::span<const double> in) noexcept;

 private:
  struct Channel {
    ChannelParameters p;
    std::vector<double> delay_line;  // ring buffer, size delay_samples + 1
    std::size_t head = 0;
    double filter_state = 0.0;
    bool filter_primed = false;
    double filter_alpha = 1.0;
  };
  double process(Channel& channel, double truth) noexcept;

  SensorParameters parameters_;
  std::array<Channel, 3> channels_;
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
      HYDROSTEER_FIELD(adc_bits, "bit", 0, 32, "A/D resolution; 0 disables quantisation."),
      HYDROSTEER_FIELD(delay_samples, "1", 0, 10000, "Transport delay in control periods."),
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
      HYDROSTEER_FIELD(dac_bits, "bit", 0, 32,
                       "D/A resolution (12-bit PCI-6126 class on the rig); 0 disables "
                       "quantisation."),
  };
};

}  // namespace hydrosteer
