// hydrosteer's own plant, where the truth is known (issue 23; docs/identification.md,
// "Coverage"): a log of the realistic rig with every parameter moved from the rig file's
// values, made by `simulate` with sensor noise a millionth of the rig's and no A/D, is fitted
// from the rig file's values. The fit uses the simulator's own plant step, so it must find the
// truth to the noise's precision: a model that differed from the simulator's (integration,
// spool warm-up, latency interpolation, friction smoothing) or a fit stopped short of its
// optimum (a static friction projected onto Coulomb's, a solve ended on a bound) would miss it
// by far more than 1e-3.
#include <cmath>
#include <map>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/app/identify.hpp"
#include "hydrosteer/app/simulate.hpp"
#include "identify_support.hpp"

namespace hydrosteer::testing {
namespace {

TEST(OwnPlant, ANoiseFreeLogIsFittedToItsTruthFromTheRigFilesValues) {
  TempDir dir;
  const std::string rig = (source_dir() / "rigs" / "realistic_rig.toml").string();
  app::ExciteRequest excite;
  excite.rig = rig;
  excite.out = dir.path() / "excite" / "experiment.toml";
  excite.settings.duration_s = 6.0;
  ASSERT_EQ(app::excite(excite).exit_code, app::ExitCode::kOk);

  // The truth: each free parameter 10-25 % from the rig file's value (static friction 450 ->
  // 380 with Coulomb 300 -> 340: a Stribeck peak of 40 N against the start's 150), half a
  // period of latency against the rig file's one.
  const std::map<std::string, double> truth{{"plant.valve.max_spool_travel_m", 8.2e-3},
                                            {"plant.valve.natural_frequency_rad_per_s", 125.0},
                                            {"plant.valve.damping_ratio", 0.8},
                                            {"plant.fluid.bulk_modulus_Pa", 8.0e8},
                                            {"plant.load.mass_kg", 120.0},
                                            {"plant.load.viscous_damping_N_s_per_m", 6000.0},
                                            {"plant.load.coulomb_friction_N", 340.0},
                                            {"plant.load.static_friction_N", 380.0},
                                            {"sensors.pressure1.offset", 50000.0},
                                            {"sensors.pressure2.offset", -30000.0}};
  constexpr double kLatencyPeriods = 0.5;
  constexpr double kNoiseScale = 1.0e-6;
  std::vector<io::ScenarioOverride> sensors;  // what the fit must know as well: its weights
  for (const auto& [channel, noise] :
       {std::pair{"position", 3.0e-5}, {"pressure1", 3.3e4}, {"pressure2", 3.3e4}}) {
    const std::string c = fmt::format("sensors.{}.", channel);
    sensors.push_back({c + "noise_std", fmt::format("{:.17g}", noise * kNoiseScale), "test"});
    sensors.push_back({c + "adc_bits", "0", "test"});
  }
  app::SimulateRequest simulate;
  simulate.scenario.config = excite.out.string();
  simulate.scenario.overrides = sensors;
  for (const auto& [key, value] : truth) {
    simulate.scenario.overrides.push_back({key, fmt::format("{:.17g}", value), "test"});
  }
  for (const char* channel : {"position", "pressure1", "pressure2"}) {
    const std::string c = fmt::format("sensors.{}.", channel);
    simulate.scenario.overrides.push_back({c + "delay_samples", "0", "test"});
    simulate.scenario.overrides.push_back(
        {c + "delay_s", fmt::format("{:.17g}", kLatencyPeriods * 1e-3), "test"});
  }
  simulate.out_dir = dir.path() / "log";
  simulate.traces = io::TraceFormat::kCsv;
  ASSERT_EQ(app::simulate(simulate).code, app::ExitCode::kOk);

  app::IdentifyRequest identify;
  identify.log = simulate.out_dir / "trace.csv";
  identify.rig = excite.out.string();
  identify.overrides = sensors;
  identify.out_dir = dir.path() / "identified";
  identify.figures = false;
  const app::IdentifyResult identified = app::identify(identify);
  fmt::print("{}", identified.text);
  ASSERT_EQ(identified.exit_code, app::ExitCode::kOk);
  const auto doc = nlohmann::json::parse(identified.document);
  std::size_t checked = 0;
  for (const auto& p : doc["parameters"]) {
    const std::string key = p["key"];
    const double estimate = p["estimate"];
    if (key == "latency_periods") {
      EXPECT_NEAR(estimate, kLatencyPeriods, 1.0e-3) << key;
      ++checked;
    } else if (const auto it = truth.find(key); it != truth.end()) {
      EXPECT_NEAR(estimate / it->second, 1.0, 1.0e-3) << key << " " << estimate;
      EXPECT_FALSE(p["at_bound"].get<bool>()) << key;
      ++checked;
    }
  }
  EXPECT_EQ(checked, truth.size() + 1);  // the leakage (0 in the rig file) is not drawn
}

}  // namespace
}  // namespace hydrosteer::testing
