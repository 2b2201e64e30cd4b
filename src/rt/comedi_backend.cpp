#include "hydrosteer/rt/comedi_backend.hpp"

#include <comedilib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace hydrosteer::rt {

namespace {

comedi_range to_comedi(const AnalogRange& r) { return comedi_range{r.min_V, r.max_V, UNIT_volt}; }

comedi_polynomial_t to_comedi(const ConversionPolynomial& p) {
  comedi_polynomial_t c{};
  for (std::size_t i = 0; i < p.coefficients.size(); ++i) c.coefficients[i] = p.coefficients[i];
  c.expansion_origin = p.expansion_origin;
  c.order = p.order;
  return c;
}

ConversionPolynomial from_comedi(const comedi_polynomial_t& c) {
  ConversionPolynomial p;
  for (std::size_t i = 0; i < p.coefficients.size(); ++i) p.coefficients[i] = c.coefficients[i];
  p.expansion_origin = c.expansion_origin;
  p.order = c.order;
  return p;
}

unsigned aref_of(AnalogReference r) {
  switch (r) {
    case AnalogReference::kGround: return AREF_GROUND;
    case AnalogReference::kCommon: return AREF_COMMON;
    case AnalogReference::kDifferential: return AREF_DIFF;
    case AnalogReference::kOther: return AREF_OTHER;
  }
  return AREF_GROUND;
}

std::string comedi_error() { return comedi_strerror(comedi_errno()); }

constexpr const char* kChannelNames[] = {"position", "pressure1", "pressure2", "valve"};

}  // namespace

ChannelConverter ChannelConverter::nominal(const AnalogRange& range, std::uint32_t maxdata) {
  if (!(range.max_V > range.min_V) || maxdata == 0) {
    throw std::invalid_argument("comedi: a range needs max > min and maxdata > 0");
  }
  ChannelConverter c;
  c.range_ = range;
  c.maxdata_ = maxdata;
  return c;
}

ChannelConverter ChannelConverter::calibrated(const ConversionPolynomial& to_volts,
                                              const ConversionPolynomial& from_volts,
                                              std::uint32_t maxdata) {
  if (to_volts.order >= to_volts.coefficients.size() ||
      from_volts.order >= from_volts.coefficients.size() || maxdata == 0) {
    throw std::invalid_argument("comedi: a calibration polynomial has order <= 3, maxdata > 0");
  }
  ChannelConverter c;
  c.calibrated_ = true;
  c.to_ = to_volts;
  c.from_ = from_volts;
  c.maxdata_ = maxdata;
  // comedi_from_physical does not clamp below zero counts: clamp the voltage to what the
  // board spans (its own to-physical polynomial at 0 and maxdata counts) before converting.
  const double at_zero = c.to_volts(0);
  const double at_full = c.to_volts(maxdata);
  c.range_ = {std::min(at_zero, at_full), std::max(at_zero, at_full)};
  return c;
}

double ChannelConverter::to_volts(std::uint32_t raw) const noexcept {
  if (calibrated_) {
    const comedi_polynomial_t p = to_comedi(to_);
    return comedi_to_physical(raw, &p);
  }
  comedi_range r = to_comedi(range_);
  return comedi_to_phys(raw, &r, maxdata_);
}

std::uint32_t ChannelConverter::from_volts(double volts) const noexcept {
  if (calibrated_) {
    const comedi_polynomial_t p = to_comedi(from_);
    const double clamped = std::clamp(volts, range_.min_V, range_.max_V);
    const lsampl_t raw = comedi_from_physical(clamped, &p);
    return raw > maxdata_ ? maxdata_ : raw;
  }
  comedi_range r = to_comedi(range_);
  return comedi_from_phys(volts, &r, maxdata_);
}

struct ComediBackend::Device {
  comedi_t* handle = nullptr;
  ~Device() {
    if (handle != nullptr) comedi_close(handle);
  }
};

ComediBackend::ComediBackend(const ComediRig& rig, double control_period_s)
    : rig_(rig), control_period_s_(control_period_s), device_(std::make_unique<Device>()) {}

void ComediBackend::configure() {
  const ComediRig& rig = rig_;
  if (device_->handle != nullptr) return;  // configured already
  std::error_code ec;
  if (!std::filesystem::exists(rig.device, ec)) {
    throw std::runtime_error(fmt::format(
        "comedi: device '{}' does not exist: no DAQ board is configured on this machine (load "
        "its comedi driver, e.g. `modprobe adv_pci1723`, or attach a legacy board with "
        "comedi_config, then check `ls -l /dev/comedi*`); nothing was started and the valve "
        "was not driven",
        rig.device));
  }
  device_->handle = comedi_open(rig.device.c_str());
  if (device_->handle == nullptr) {
    throw std::runtime_error(fmt::format(
        "comedi: cannot open '{}': {} (permissions? the user needs read/write access, e.g. the "
        "iocard group); nothing was started and the valve was not driven",
        rig.device, comedi_error()));
  }
  comedi_calibration_t* software = nullptr;
  const auto release = [&] {
    if (software != nullptr) comedi_cleanup_calibration(software);
  };
  const ComediChannel* const channels[] = {&rig.position, &rig.pressure1, &rig.pressure2,
                                           &rig.valve};
  try {
    const int subdevices = comedi_get_n_subdevices(device_->handle);
    for (std::size_t i = 0; i < 4; ++i) {
      const ComediChannel& c = *channels[i];
      const auto fail = [&](const std::string& what) {
        throw std::runtime_error(fmt::format(
            "comedi: [{}] subdevice {} channel {} range {} on '{}': {}; nothing was started and "
            "the valve was not driven",
            kChannelNames[i], c.subdevice, c.channel, c.range, rig.device, what));
      };
      const auto sub = static_cast<unsigned>(c.subdevice);
      const auto chan = static_cast<unsigned>(c.channel);
      const auto range = static_cast<unsigned>(c.range);
      if (c.subdevice >= subdevices) fail(fmt::format("the board has {} subdevices", subdevices));
      const int type = comedi_get_subdevice_type(device_->handle, sub);
      const bool output = i == 3;
      if (type != (output ? COMEDI_SUBD_AO : COMEDI_SUBD_AI)) {
        fail(output ? "not an analogue output subdevice" : "not an analogue input subdevice");
      }
      if (c.channel >= comedi_get_n_channels(device_->handle, sub)) fail("no such channel");
      if (c.range >= comedi_get_n_ranges(device_->handle, sub, chan)) fail("no such range");
      const lsampl_t maxdata = comedi_get_maxdata(device_->handle, sub, chan);
      const comedi_range* r = comedi_get_range(device_->handle, sub, chan, range);
      if (r == nullptr || maxdata == 0) fail(comedi_error());
      if (r->unit != UNIT_volt) fail("the range is not in volts");
      comedi_polynomial_t to{};
      comedi_polynomial_t from{};
      switch (c.calibration) {
        case CalibrationSource::kNone:
          converters_[i] = ChannelConverter::nominal({r->min, r->max}, maxdata);
          break;
        case CalibrationSource::kHardware:
          if (comedi_get_hardcal_converter(device_->handle, sub, chan, range, COMEDI_TO_PHYSICAL,
                                           &to) < 0 ||
              comedi_get_hardcal_converter(device_->handle, sub, chan, range,
                                           COMEDI_FROM_PHYSICAL, &from) < 0) {
            fail("the board has no hardware calibration (use calibration = \"software\" after "
                 "comedi_soft_calibrate, or \"none\")");
          }
          converters_[i] = ChannelConverter::calibrated(from_comedi(to), from_comedi(from), maxdata);
          break;
        case CalibrationSource::kSoftware: {
          if (software == nullptr) {
            std::string path = rig.calibration_file;
            if (path.empty()) {
              char* default_path = comedi_get_default_calibration_path(device_->handle);
              if (default_path != nullptr) {
                path = default_path;
                std::free(default_path);
              }
            }
            software = comedi_parse_calibration_file(path.c_str());
            if (software == nullptr) {
              fail(fmt::format("cannot read the calibration file '{}' (run comedi_soft_calibrate)",
                               path));
            }
          }
          if (comedi_get_softcal_converter(sub, chan, range, COMEDI_TO_PHYSICAL, software, &to) < 0 ||
              comedi_get_softcal_converter(sub, chan, range, COMEDI_FROM_PHYSICAL, software,
                                           &from) < 0) {
            fail("the calibration file has no entry for it");
          }
          converters_[i] = ChannelConverter::calibrated(from_comedi(to), from_comedi(from), maxdata);
          break;
        }
      }
    }
  } catch (...) {
    release();
    comedi_close(device_->handle);
    device_->handle = nullptr;
    throw;
  }
  release();
}

void ComediBackend::activate() {
  if (device_->handle == nullptr) {
    throw std::logic_error("comedi: activate() before configure()");
  }
  // The first thing that moves: the valve goes to its safe command.
  if ((write(0, rig_.safe_voltage_V).flags & kWriteFailed) != 0) {
    throw std::runtime_error(fmt::format("comedi: cannot write the safe voltage to '{}': {}",
                                         rig_.device, comedi_error()));
  }
  stale_ticks_ = 0;
}

void ComediBackend::deactivate() noexcept {
  if (device_ && device_->handle != nullptr) (void)write(0, rig_.safe_voltage_V);
}

ComediBackend::~ComediBackend() { deactivate(); }

ReadResult ComediBackend::read(std::int64_t tick) noexcept {
  const ComediChannel* const channels[] = {&rig_.position, &rig_.pressure1, &rig_.pressure2};
  double values[3] = {};
  bool ok = true;
  for (std::size_t i = 0; i < 3; ++i) {
    const ComediChannel& c = *channels[i];
    lsampl_t raw = 0;
    if (comedi_data_read(device_->handle, static_cast<unsigned>(c.subdevice),
                         static_cast<unsigned>(c.channel), static_cast<unsigned>(c.range),
                         aref_of(c.reference), &raw) < 0) {
      ok = false;
      break;
    }
    values[i] = to_physical(c, converters_[i].to_volts(raw));
  }
  ReadResult r;
  if (ok) {
    last_.time_s = static_cast<double>(tick) * control_period_s_;
    last_.position_m = values[0];
    last_.pressure1_Pa = values[1];
    last_.pressure2_Pa = values[2];
    stale_ticks_ = 0;
  } else {
    ++stale_ticks_;
    r.flags = kDeviceError | kMeasurementStale;
  }
  r.measurement = last_;
  r.stale_ticks = stale_ticks_;
  return r;
}

WriteResult ComediBackend::write(std::int64_t, double voltage_V) noexcept {
  const ComediChannel& c = rig_.valve;
  const lsampl_t raw = converters_[3].from_volts(to_board_volts(c, voltage_V));
  if (comedi_data_write(device_->handle, static_cast<unsigned>(c.subdevice),
                        static_cast<unsigned>(c.channel), static_cast<unsigned>(c.range),
                        aref_of(c.reference), raw) < 0) {
    return {kWriteFailed};
  }
  return {kHardwareOk};
}

}  // namespace hydrosteer::rt
