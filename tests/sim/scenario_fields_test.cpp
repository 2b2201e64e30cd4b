// Numeric scenario keys resolved by walking scenario_tables() (sim/scenario_fields.hpp).
#include "hydrosteer/sim/scenario_fields.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace hydrosteer::sim {
namespace {

std::string error_of(const Scenario& s, std::string_view key) {
  try {
    (void)find_scenario_field(s, key);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

bool has_key(const Scenario& s, std::string_view key) {
  const auto keys = scenario_field_keys(s);
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

TEST(ScenarioFields, ResolvesAPlantKeyWithUnitBoundsAndReference) {
  Scenario s;
  const ScenarioField f = find_scenario_field(s, "plant.load.mass_kg");
  EXPECT_EQ(f.key, "plant.load.mass_kg");
  EXPECT_EQ(f.unit, "kg");
  EXPECT_FALSE(f.bounds.contains(0.0));
  EXPECT_TRUE(f.bounds.contains(120.0));
  Scenario copy = s;
  f.ref(copy) = 123.0;
  EXPECT_EQ(copy.plant.load.mass_kg, 123.0);
  EXPECT_EQ(s.plant.load.mass_kg, Scenario{}.plant.load.mass_kg);
  // Shared tables and sensor channels.
  find_scenario_field(s, "sensors.pressure2.offset").ref(copy) = 5.0e4;
  EXPECT_EQ(copy.sensors.pressure2.offset, 5.0e4);
  find_scenario_field(s, "plant.valve.natural_frequency_rad_per_s").ref(copy) = 300.0;
  EXPECT_EQ(copy.plant.valve.natural_frequency_rad_per_s, 300.0);
  find_scenario_field(s, "disturbance.on_s").ref(copy) = 1.0;
  EXPECT_EQ(copy.disturbance.on_s, 1.0);
}

TEST(ScenarioFields, VariantKeysOnlyForTheSelectedAlternative) {
  Scenario s;  // reference: sine; controller: proportional; disturbance: none
  EXPECT_TRUE(has_key(s, "reference.amplitude_m"));
  EXPECT_FALSE(has_key(s, "reference.peak_amplitude_m"));
  const std::string message = error_of(s, "reference.peak_amplitude_m");
  EXPECT_NE(message.find("not a numeric key of this scenario"), std::string::npos) << message;
  s.reference = MultiSineSpec{};
  s.controller = control::AbsmcDoGains{};
  s.disturbance.profile = RandomForceSpec{};
  EXPECT_TRUE(has_key(s, "reference.peak_amplitude_m"));
  EXPECT_FALSE(has_key(s, "reference.amplitude_m"));
  EXPECT_TRUE(has_key(s, "controller.k1_per_s"));
  const ScenarioField f = find_scenario_field(s, "disturbance.amplitude_N");
  Scenario copy = s;
  f.ref(copy) = 250.0;
  EXPECT_EQ(std::get<RandomForceSpec>(copy.disturbance.profile).amplitude_N, 250.0);
}

TEST(ScenarioFields, OptionalTablesOnlyWhenPresentAndOpenLoopHasNoController) {
  Scenario s;
  EXPECT_FALSE(has_key(s, "controller.design_plant.load.mass_kg"));
  s.design_plant = s.plant;
  const ScenarioField f = find_scenario_field(s, "controller.design_plant.load.mass_kg");
  Scenario copy = s;
  f.ref(copy) = 90.0;
  EXPECT_EQ(copy.design_plant->load.mass_kg, 90.0);
  EXPECT_EQ(copy.plant.load.mass_kg, s.plant.load.mass_kg);

  Scenario open;
  open.open_loop = true;
  EXPECT_FALSE(has_key(open, "controller.proportional_V_per_m"));
  EXPECT_TRUE(has_key(open, "open_loop.amplitude_m"));
}

TEST(ScenarioFields, IntegerAndNonNumericKeysAreRefusedByName) {
  const Scenario s;
  EXPECT_NE(error_of(s, "sensors.seed").find("an integer key"), std::string::npos);
  EXPECT_NE(error_of(s, "simulation.plant_substeps").find("an integer key"), std::string::npos);
  EXPECT_NE(error_of(s, "sensors.position.adc_bits").find("campaigns sample real parameters"),
            std::string::npos);
  EXPECT_NE(error_of(s, "plant.valve.dynamics").find("a choice"), std::string::npos);
  EXPECT_NE(error_of(s, "sensors.ideal").find("a boolean"), std::string::npos);
}

TEST(ScenarioFields, UnknownKeySuggestsTheNearestAndListsTheValidOnes) {
  const Scenario s;
  const std::string message = error_of(s, "plant.load.mas_kg");
  EXPECT_NE(message.find("did you mean 'plant.load.mass_kg'?"), std::string::npos) << message;
  EXPECT_NE(message.find("valid: plant.fluid.supply_pressure_Pa, "), std::string::npos)
      << message;
  EXPECT_EQ(scenario_field_keys(s).front(), "plant.fluid.supply_pressure_Pa");
}

}  // namespace
}  // namespace hydrosteer::sim
