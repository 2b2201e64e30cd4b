#pragma once
/// \file
/// The comedi backend (Debian's libcomedi): reads the position and the two chamber pressures
/// from the A/D, writes the valve command to the D/A, as rt::ComediRig maps them.
///
/// Lifecycle (hardware.hpp): configure checks everything before anything moves: the device
/// file exists and opens, every subdevice / channel / range exists, the calibration asked for
/// is available; activate writes the safe voltage (the first thing that moves). Any problem
/// throws std::runtime_error naming the device, the channel and what to do. read/write are
/// noexcept, allocate nothing (comedi_data_read / comedi_data_write are one ioctl each) and
/// report failures through flags; deactivate (and the destructor) writes the safe voltage
/// again.
///
/// Raw counts <-> volts go through comedilib's own functions, wrapped in ChannelConverter so
/// they are unit-tested without a device.

#include <array>
#include <cstdint>
#include <memory>

#include "hydrosteer/rt/comedi_config.hpp"
#include "hydrosteer/rt/hardware.hpp"

namespace hydrosteer::rt {

/// A board range in volts (comedi_range with UNIT_volt).
struct AnalogRange {
  double min_V = -10.0;
  double max_V = 10.0;
};

/// comedilib's calibration polynomial (comedi_polynomial_t):
/// y = sum_i coefficients[i] (x - expansion_origin)^i, i = 0..order.
struct ConversionPolynomial {
  std::array<double, 4> coefficients{};
  double expansion_origin = 0.0;
  unsigned order = 0;
};

/// Raw counts <-> board volts of one channel, by comedilib's conversions.
class ChannelConverter {
 public:
  /// The nominal range: comedi_to_phys / comedi_from_phys.
  [[nodiscard]] static ChannelConverter nominal(const AnalogRange& range, std::uint32_t maxdata);
  /// Calibrated: comedi_to_physical / comedi_from_physical with the two polynomials.
  [[nodiscard]] static ChannelConverter calibrated(const ConversionPolynomial& to_volts,
                                                   const ConversionPolynomial& from_volts,
                                                   std::uint32_t maxdata);

  /// Volts of a raw sample. NaN for a sample at either rail with the nominal range (comedilib's
  /// default out-of-range behaviour, COMEDI_OOR_NAN): a saturated input is never taken as real.
  [[nodiscard]] double to_volts(std::uint32_t raw) const noexcept;
  /// Raw counts for a voltage, clamped to [0, maxdata].
  [[nodiscard]] std::uint32_t from_volts(double volts) const noexcept;
  [[nodiscard]] std::uint32_t maxdata() const noexcept { return maxdata_; }

 private:
  bool calibrated_ = false;
  AnalogRange range_{};  ///< nominal: the board range; calibrated: the span of the counts
  ConversionPolynomial to_{};
  ConversionPolynomial from_{};
  std::uint32_t maxdata_ = 0;
};

/// Physical value of a channel from board volts (and back for the output).
[[nodiscard]] constexpr double to_physical(const ComediChannel& c, double volts) noexcept {
  return c.offset + c.unit_per_volt * volts;
}
[[nodiscard]] constexpr double to_board_volts(const ComediChannel& c, double physical) noexcept {
  return (physical - c.offset) / c.unit_per_volt;
}

class ComediBackend {
 public:
  /// Holds the rig; `control_period_s` stamps the measurements' time (t_k = k T_c).
  ComediBackend(const ComediRig& rig, double control_period_s);
  ~ComediBackend();
  /// Opens and checks the rig (throws std::runtime_error); nothing is written.
  void configure();
  /// Writes the safe voltage (throws std::runtime_error if the D/A refuses it).
  void activate();
  /// Writes the safe voltage.
  void deactivate() noexcept;
  ComediBackend(const ComediBackend&) = delete;
  ComediBackend& operator=(const ComediBackend&) = delete;

  [[nodiscard]] ReadResult read(std::int64_t tick) noexcept;
  [[nodiscard]] WriteResult write(std::int64_t tick, double voltage_V) noexcept;
  [[nodiscard]] double safe_voltage() const noexcept { return rig_.safe_voltage_V; }

 private:
  struct Device;  // the comedi_t handle (comedilib types stay in the .cpp)
  ComediRig rig_;
  double control_period_s_;
  std::unique_ptr<Device> device_;
  std::array<ChannelConverter, 4> converters_{};  // position, pressure1, pressure2, valve
  control::Measurement last_{};
  std::uint32_t stale_ticks_ = 0;
};
static_assert(HardwareInterface<ComediBackend>);

}  // namespace hydrosteer::rt
