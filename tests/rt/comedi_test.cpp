// The comedi backend without a device: conversions through comedilib's own functions on
// constructed ranges and polynomials, the rig file, and a clear error for a missing board.
#include "hydrosteer/rt/comedi_backend.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "../io/io_test_support.hpp"
#include "hydrosteer/io/comedi_rig.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::rt {
namespace {

constexpr std::uint32_t k16Bit = 65535;
constexpr std::uint32_t k12Bit = 4095;

TEST(ComediConversion, NominalSixteenBitRangeIsLinearOverTheCounts) {
  const auto c = ChannelConverter::nominal({-10.0, 10.0}, k16Bit);
  for (const std::uint32_t raw : {1u, 100u, 32767u, 32768u, 40000u, 65534u}) {
    EXPECT_DOUBLE_EQ(c.to_volts(raw), -10.0 + 20.0 * raw / 65535.0) << raw;
  }
  EXPECT_EQ(c.from_volts(-10.0), 0u);
  EXPECT_EQ(c.from_volts(10.0), k16Bit);
  EXPECT_EQ(c.from_volts(0.0), 32768u);  // 32767.5 rounds up
  // One LSB is 20 V / 65535 = 0.305 mV: a round trip stays within half of it.
  for (const double v : {-9.9, -1.234, 0.001, 3.3, 9.99}) {
    EXPECT_NEAR(c.to_volts(c.from_volts(v)), v, 0.5 * 20.0 / 65535.0 + 1e-12) << v;
  }
}

TEST(ComediConversion, OutputsClampToTheBoardAndRailReadingsAreNotANumber) {
  const auto dac = ChannelConverter::nominal({-10.0, 10.0}, k12Bit);
  EXPECT_EQ(dac.from_volts(25.0), k12Bit);
  EXPECT_EQ(dac.from_volts(-25.0), 0u);
  // comedilib's default out-of-range behaviour: a sample at a rail may be anything beyond it.
  EXPECT_TRUE(std::isnan(dac.to_volts(0)));
  EXPECT_TRUE(std::isnan(dac.to_volts(k12Bit)));
  const auto unipolar = ChannelConverter::nominal({0.0, 10.0}, k16Bit);
  EXPECT_DOUBLE_EQ(unipolar.to_volts(32768), 10.0 * 32768 / 65535.0);
}

TEST(ComediConversion, CalibratedPolynomialsAreEvaluatedAboutTheirOrigin) {
  // A board whose gain is 0.1 % high and offset 2 mV, as comedi_soft_calibrate would report:
  // volts = -10.002 + (20.02 / 65535) (raw - 0) ... written about the mid-scale origin.
  ConversionPolynomial to;
  to.order = 2;
  to.expansion_origin = 32767.5;
  to.coefficients = {0.002, 20.02 / 65535.0, 1e-12, 0.0};
  ConversionPolynomial from;
  from.order = 1;
  from.expansion_origin = 0.002;
  from.coefficients = {32767.5, 65535.0 / 20.02, 0.0, 0.0};
  const auto c = ChannelConverter::calibrated(to, from, k16Bit);
  for (const std::uint32_t raw : {0u, 1000u, 32768u, 65535u}) {
    const double x = raw - 32767.5;
    EXPECT_NEAR(c.to_volts(raw), 0.002 + 20.02 / 65535.0 * x + 1e-12 * x * x, 1e-12) << raw;
  }
  EXPECT_EQ(c.from_volts(0.002), 32768u);  // 32767.5 rounds to nearest
  // Beyond the board: clamped to the voltage the end counts stand for.
  EXPECT_EQ(c.from_volts(50.0), c.from_volts(c.to_volts(k16Bit)));
  EXPECT_EQ(c.from_volts(-50.0), c.from_volts(c.to_volts(0)));
  to.order = 1;  // with exact inverses the ends are the end counts
  const auto linear = ChannelConverter::calibrated(to, from, k16Bit);
  EXPECT_EQ(linear.from_volts(50.0), k16Bit);
  EXPECT_EQ(linear.from_volts(-50.0), 0u);
  EXPECT_THROW((void)ChannelConverter::calibrated({{}, 0.0, 4}, from, k16Bit),
               std::invalid_argument);
}

TEST(ComediConversion, ChannelScalingMapsBoardVoltsToSiUnitsAndBack) {
  ComediRig rig;
  EXPECT_DOUBLE_EQ(to_physical(rig.position, 10.0), 0.25);      // m
  EXPECT_DOUBLE_EQ(to_physical(rig.pressure1, 10.0), 20.0e6);   // Pa
  ComediChannel valve = rig.valve;
  valve.unit_per_volt = 2.0;  // an amplifier input of +-20 V behind a +-10 V D/A
  valve.offset = 0.5;
  EXPECT_DOUBLE_EQ(to_board_volts(valve, 4.5), 2.0);
  EXPECT_DOUBLE_EQ(to_physical(valve, to_board_volts(valve, -3.0)), -3.0);
}

TEST(ComediBackend, AMissingDeviceIsAClearErrorBeforeAnythingMoves) {
  ComediRig rig;
  rig.device = "/dev/comedi-hydrosteer-test-absent";
  try {
    ComediBackend backend(rig, 1e-3);  // holds the rig; opens nothing
    backend.configure();
    FAIL() << "opened a device that does not exist";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("does not exist"), std::string::npos) << what;
    EXPECT_NE(what.find("valve was not driven"), std::string::npos) << what;
  }
}

TEST(ComediRigFile, TheShippedPaperRigLoadsWithItsMapping) {
  const ComediRig rig =
      io::load_comedi_rig(hydrosteer::testing::source_dir() / "rigs" / "paper_pci1723.toml");
  EXPECT_EQ(rig.device, "/dev/comedi0");
  EXPECT_EQ(rig.position.subdevice, 0);
  EXPECT_EQ(rig.pressure2.channel, 2);
  EXPECT_EQ(rig.valve.subdevice, 1);
  EXPECT_DOUBLE_EQ(rig.position.unit_per_volt, 0.025);
  EXPECT_EQ(rig.valve.calibration, CalibrationSource::kNone);
}

TEST(ComediRigFile, UnknownKeysBadValuesAndMissingChannelsAreErrorsWithTheirPlace) {
  const std::string channels =
      "[position]\n[pressure1]\n[pressure2]\n[valve]\nsubdevice = 1\n";
  EXPECT_NO_THROW((void)io::parse_comedi_rig(channels, "rig.toml"));
  try {
    (void)io::parse_comedi_rig("[position]\nchanel = 1\n[pressure1]\n[pressure2]\n[valve]\n",
                               "rig.toml");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.where().line, 2u);
    EXPECT_EQ(e.key(), "position.chanel");
    EXPECT_NE(std::string(e.what()).find("channel"), std::string::npos) << e.what();
  }
  try {
    (void)io::parse_comedi_rig("[position]\n[pressure1]\n[valve]\n", "rig.toml");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.key(), "pressure2");
  }
  EXPECT_THROW((void)io::parse_comedi_rig(channels + "reference = \"diff\"\n", "rig.toml"),
               io::InputError);
  EXPECT_THROW((void)io::parse_comedi_rig(channels + "unit_per_volt = 0.0\n", "rig.toml"),
               io::InputError);
}

}  // namespace
}  // namespace hydrosteer::rt
