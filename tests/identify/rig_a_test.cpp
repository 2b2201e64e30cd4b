// Rig A (tests/identify/data: two logs of one rig made by an independent simulator, Hopsan):
// identify on the training log, validate on the other; the fits against the caps the sensor
// noise sets (issue 23: tracking error at least 0.95 of its cap, load pressure 0.90). The
// identified model stays in HYDROSTEER_RIG_A_IDENTIFIED_DIR for freqresp.cli_rig_identified (the
// fixture rig_a_identified, tests/CMakeLists.txt): one identification for both.
#include <filesystem>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "hydrosteer/app/identify.hpp"
#include "identify_support.hpp"

namespace hydrosteer::testing {
namespace {

const identify::SignalFit& fit_of(const std::vector<identify::SignalFit>& fits,
                                  std::string_view signal) {
  for (const auto& f : fits) {
    if (f.signal == signal) return f;
  }
  throw std::runtime_error(fmt::format("no fit of {}", signal));
}

TEST(RigA, IdentifiedOnTrainReproducesValidWithinTheNoiseCaps) {
  TempDir dir;
  const std::filesystem::path kept = HYDROSTEER_RIG_A_IDENTIFIED_DIR;
  std::filesystem::remove_all(kept);  // never an earlier build's model for the fixture's user
  app::IdentifyRequest request;
  request.log = rig_a_log("train");
  request.rig = rig_a_file().string();
  request.out_dir = kept / "identified";
  request.figures = false;  // the data only: the figures are python/plot_identification.py's
  const app::IdentifyResult identified = app::identify(request);
  fmt::print("{}", identified.text);
  for (const auto& w : identified.warnings) fmt::print("{}\n", w);
  ASSERT_EQ(identified.exit_code, app::ExitCode::kOk);
  ASSERT_EQ(identified.files.size(), 3u);

  app::ValidateRequest validate;
  validate.model = (request.out_dir / app::kIdentifiedScenarioFile).string();
  validate.log = rig_a_log("valid");
  validate.out_dir = dir.path() / "validated";
  validate.figures = false;
  const app::ValidateResult validated = app::validate_model(validate);
  fmt::print("{}", validated.text);
  ASSERT_EQ(validated.exit_code, app::ExitCode::kOk);
  // The caps: 5 um position noise and the 16-bit A/D over 0.5 m (2.2 um rms) against the valid
  // log's 1.00 mm rms tracking error; 20 kPa per pressure sensor, sqrt(2) of it in p1 - p2,
  // against its 391 kPa rms load pressure: about 99.5 % and 92.8 % (the figures).
  const auto& tracking = fit_of(validated.fits, "tracking_error");
  const auto& load = fit_of(validated.fits, "load_pressure");
  EXPECT_NEAR(tracking.noise_cap_percent, 99.46, 0.02);
  EXPECT_NEAR(load.noise_cap_percent, 92.77, 0.02);
  EXPECT_GE(tracking.fraction_of_cap, 0.95);
  EXPECT_GE(load.fraction_of_cap, 0.90);
  // A model that is only the data sheet's start values does not get there (the test can fail).
  app::ValidateRequest start = validate;
  start.model = rig_a_file().string();
  start.out_dir = dir.path() / "start";
  const app::ValidateResult unfitted = app::validate_model(start);
  fmt::print("the rig file's start values:\n{}", unfitted.text);
  EXPECT_LT(fit_of(unfitted.fits, "load_pressure").fraction_of_cap, 0.90);
}

}  // namespace
}  // namespace hydrosteer::testing
