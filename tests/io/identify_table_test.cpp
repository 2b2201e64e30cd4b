// The [identify] table of a scenario (sim/identify_spec.hpp, io/identify_table.cpp): read from
// a rig file, written back by scenario_to_toml unchanged, refused with file:line and the key.
#include <fstream>

#include <gtest/gtest.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

std::filesystem::path rig_a() { return testing::source_dir() / "rigs" / "hopsan_rigA.toml"; }

TEST(IdentifyTable, TheRigFileSaysHowItsLogsAreReadAndWhatIsEstimated) {
  const sim::Scenario rig = load_scenario(rig_a());
  ASSERT_TRUE(rig.identify.has_value());
  const sim::IdentifySpec& spec = *rig.identify;
  EXPECT_EQ(spec.replay, sim::ReplayMode::kClosedLoop);
  EXPECT_EQ(spec.pressure_datum, sim::PressureDatum::kAbsolute);
  EXPECT_EQ(spec.columns.time, "t_s");
  EXPECT_EQ(spec.columns.pressure2, "p2_Pa");
  EXPECT_EQ(spec.units.pressure1, sim::PressureUnit::kPascal);
  // Dotted keys written bare nest in TOML; the loader joins them again.
  std::vector<std::string> keys;
  for (const auto& f : spec.free) keys.push_back(f.key);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "plant.load.mass_kg"), keys.end());
  for (const auto& f : spec.free) {
    if (f.key == "plant.load.mass_kg") {
      EXPECT_EQ(f.lower, 60.0);
      EXPECT_EQ(f.upper, 140.0);
    } else {
      EXPECT_FALSE(f.has_bounds()) << f.key;  // [] : the default interval
    }
  }
  // The default interval of a relative entry scales with the rig file's value.
  const auto flow = sim::resolve_free_parameter(rig, {"plant.valve.max_spool_travel_m"});
  EXPECT_DOUBLE_EQ(flow.lower, 0.2 * 7.49e-3);
  EXPECT_DOUBLE_EQ(flow.upper, 5.0 * 7.49e-3);
  EXPECT_EQ(flow.start, 7.49e-3);
}

TEST(IdentifyTable, ScenarioToTomlWritesItBackUnchanged) {
  const sim::Scenario rig = load_scenario(rig_a());
  const sim::Scenario again = parse_scenario(scenario_to_toml(rig), "written", rig_a().parent_path());
  ASSERT_TRUE(again.identify.has_value());
  EXPECT_EQ(again.identify->columns, rig.identify->columns);
  EXPECT_EQ(again.identify->units, rig.identify->units);
  EXPECT_EQ(again.identify->replay, rig.identify->replay);
  EXPECT_EQ(again.identify->pressure_datum, rig.identify->pressure_datum);
  std::vector<sim::FreeParameterSpec> a = rig.identify->free, b = again.identify->free;
  const auto by_key = [](const auto& x, const auto& y) { return x.key < y.key; };
  std::sort(a.begin(), a.end(), by_key);
  std::sort(b.begin(), b.end(), by_key);
  EXPECT_EQ(a, b);
  // A scenario without the table writes none.
  EXPECT_EQ(scenario_to_toml(builtin_scenario("nominal")).find("[identify"), std::string::npos);
}

std::string error_of(const std::string& toml) {
  try {
    (void)parse_scenario(toml, "rig.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(IdentifyTable, MistakesAreRefusedWithTheirLineAndKey) {
  const auto starts = [](const std::string& text, const std::string& head) {
    return text.rfind(head, 0) == 0;
  };
  EXPECT_EQ(error_of("[identify]\nreplay = 'closed'\n"),
            "rig.toml:2:10: identify.replay: 'closed' is not a valid choice; valid: closed_loop, "
            "open_loop");
  std::string e = error_of("[identify]\nsegment_seconds = 0.1\n");
  EXPECT_TRUE(starts(e, "rig.toml:2:1: identify.segment_seconds: unknown key")) << e;
  e = error_of("[identify.units]\npressure1 = 'mbar'\n");
  EXPECT_TRUE(starts(e, "rig.toml:2:13: identify.units.pressure1: 'mbar' is not a valid choice"))
      << e;
  EXPECT_EQ(error_of("[identify.free]\nplant.load.mass_kg = [100.0]\n"),
            "rig.toml:2:22: identify.free.plant.load.mass_kg: expected [LO, HI] (two numbers, "
            "the search interval in the key's unit) or [] (its default interval); got an array");
  e = error_of("[identify.free]\nplant.load.mass = []\n");
  EXPECT_TRUE(starts(e, "rig.toml:2:12: identify.free.plant.load.mass: 'plant.load.mass' is not "
                        "a numeric key of this scenario; did you mean 'plant.load.mass_kg'?"))
      << e;
}

}  // namespace
}  // namespace hydrosteer::io
