#pragma once
/// \file
/// The channel, range and calibration mapping of a comedi DAQ rig (a TOML file, loaded and
/// validated by io::load_comedi_rig; layout in docs/realtime.md, "Running on a real rig").
///
/// Defaults are the paper's rig (Section 4.1): a 16-bit A/D board (the paper names the
/// PCI-1723) reading the MTS position sensor and the two 0-20 MPa pressure transducers, and a
/// D/A board driving the servo-valve amplifier. Each channel maps board volts to the physical
/// quantity linearly: physical = offset + unit_per_volt * volts; for the valve output the
/// physical quantity is the command voltage at the amplifier input, so volts at the board =
/// (command_V - offset) / unit_per_volt. Raw counts <-> volts use comedilib's own conversions
/// (comedi_to_phys / comedi_from_phys on the channel's range, or comedi_to_physical /
/// comedi_from_physical with the board's calibration polynomials).

#include <cstdint>
#include <string>
#include <tuple>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::rt {

/// comedi's analogue reference of a channel (AREF_GROUND, AREF_COMMON, AREF_DIFF, AREF_OTHER).
enum class AnalogReference : std::uint8_t { kGround = 0, kCommon, kDifferential, kOther };

/// Where the raw <-> volts conversion comes from.
enum class CalibrationSource : std::uint8_t {
  kNone = 0,   ///< the nominal range (comedi_to_phys / comedi_from_phys)
  kHardware,   ///< the board's hardware-calibrated polynomial (comedi_get_hardcal_converter)
  kSoftware,   ///< a comedi_soft_calibrate file (comedi_get_softcal_converter)
};

struct ComediChannel {
  int subdevice = 0;
  int channel = 0;
  int range = 0;  ///< index into the subdevice's range table (comedi_board_info lists them)
  AnalogReference reference = AnalogReference::kGround;
  CalibrationSource calibration = CalibrationSource::kNone;
  double unit_per_volt = 1.0;  ///< physical unit (m, Pa or V) per board volt, > 0
  double offset = 0.0;         ///< physical value at 0 board volts
};

struct ComediRig {
  std::string device = "/dev/comedi0";
  /// The software calibration file; empty: comedilib's default path for the board.
  std::string calibration_file;
  /// The valve command that makes the rig safe (null: the critically centred valve), V.
  double safe_voltage_V = 0.0;
  /// Position: +-10 V over the 500 mm MTS sensor's +-0.25 m span -> 0.025 m/V.
  ComediChannel position{0, 0, 0, AnalogReference::kGround, CalibrationSource::kNone, 0.025, 0.0};
  /// Pressures: 0-10 V over the 0-20 MPa transducers -> 2 MPa/V.
  ComediChannel pressure1{0, 1, 0, AnalogReference::kGround, CalibrationSource::kNone, 2.0e6, 0.0};
  ComediChannel pressure2{0, 2, 0, AnalogReference::kGround, CalibrationSource::kNone, 2.0e6, 0.0};
  /// Valve: the D/A's +-10 V straight into the amplifier's +-10 V input.
  ComediChannel valve{1, 0, 0, AnalogReference::kGround, CalibrationSource::kNone, 1.0, 0.0};
};

}  // namespace hydrosteer::rt

namespace hydrosteer {

template <>
struct Describe<rt::ComediChannel> {
  using S = rt::ComediChannel;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(unit_per_volt, "channel unit per V", {1.0e-12, 1.0e12},
                       "Physical value per board volt: m/V, Pa/V, or amplifier V per D/A V for "
                       "the valve."),
      HYDROSTEER_FIELD(offset, "channel unit", {-1.0e12, 1.0e12},
                       "Physical value at 0 board volts."),
      HYDROSTEER_FIELD(subdevice, "1", 0, 255, "comedi subdevice index (comedi_board_info)."),
      HYDROSTEER_FIELD(channel, "1", 0, 65535, "Channel on that subdevice."),
      HYDROSTEER_FIELD(range, "1", 0, 255, "Range index in the subdevice's range table."),
      HYDROSTEER_FIELD(reference, {"ground", "common", "differential", "other"},
                       "Analogue reference (comedi AREF_GROUND, AREF_COMMON, AREF_DIFF, "
                       "AREF_OTHER)."),
      HYDROSTEER_FIELD(calibration, {"none", "hardware", "software"},
                       "Raw <-> volts: 'none' the nominal range; 'hardware' the board's "
                       "calibrated polynomial; 'software' the comedi_soft_calibrate file."),
  };
};

template <>
struct Describe<rt::ComediRig> {
  using S = rt::ComediRig;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(safe_voltage_V, "V", {-10.0, 10.0},
                       "Valve command written at start, on a fault and at the end (null: centred "
                       "valve)."),
      HYDROSTEER_FIELD(device, TextRule::kNonEmpty, "comedi device file."),
      HYDROSTEER_FIELD(calibration_file, TextRule::kAny,
                       "comedi_soft_calibrate output for 'software' channels; empty: the board's "
                       "default."),
  };
};

}  // namespace hydrosteer
