// Each malformed config under tests/io/data gets its own clear error: file, line, the key and
// what would be valid.
#include <string>

#include <gtest/gtest.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

struct Case {
  const char* file;
  unsigned line;         ///< where the error must point (0: no line, e.g. a missing file)
  const char* key;       ///< the key the error names
  const char* expected;  ///< a fragment of what it says
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class MalformedConfig : public ::testing::TestWithParam<Case> {};

TEST_P(MalformedConfig, NamesFileLineKeyAndWhatIsValid) {
  const Case& c = GetParam();
  const auto path = testing::io_data(c.file);
  try {
    (void)load_scenario(path);
    FAIL() << c.file << " was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.where().file, path.string()) << what;
    EXPECT_EQ(e.where().line, c.line) << what;
    EXPECT_EQ(e.key(), c.key) << what;
    EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    const std::string location = c.line == 0 ? path.string()
                                             : path.string() + ":" + std::to_string(c.line);
    EXPECT_EQ(what.rfind(location, 0), 0u) << what;  // starts with file:line
  }
}

INSTANTIATE_TEST_SUITE_P(
    Io, MalformedConfig,
    ::testing::Values(
        Case{"misspelt_key.toml", 3, "plant.cylinder.strok_m", "did you mean 'stroke_m'?"},
        Case{"wrong_type.toml", 3, "plant.fluid.supply_pressure_Pa",
             "expected a number in Pa, got a string"},
        Case{"out_of_range.toml", 2, "plant.load.mass_kg", "must be a finite value in (0, inf) kg"},
        Case{"stroke_exceeds_volume.toml", 2, "plant.cylinder.stroke_m",
             "must be below total_volume_m3 / piston_area_m2"},
        Case{"spool_velocity_limit_on_static_valve.toml", 3,
             "plant.valve.spool_velocity_limit_m_per_s", "needs valve.dynamics = 'second_order'"},
        Case{"unknown_section.toml", 1, "controler", "did you mean 'controller'?"},
        Case{"unknown_reference_kind.toml", 2, "reference.kind", "did you mean 'sine'?"},
        Case{"unknown_controller_type.toml", 2, "controller.type", "did you mean 'proportional'?"},
        Case{"bad_choice.toml", 2, "simulation.integrator", "valid: rk4, euler, cvode"},
        Case{"integer_expected.toml", 2, "simulation.plant_substeps", "expected an integer"},
        Case{"duration_not_multiple.toml", 2, "simulation.duration_s",
             "integer multiple of control_period_s"},
        Case{"syntax_error.toml", 1, "", "TOML syntax error"},
        Case{"missing_csv.toml", 3, "reference.path", "no_such_file.csv: cannot read CSV file"},
        Case{"bad_csv_value.toml", 3, "reference.path", "bad_value.csv:3:7: position_m: 'abc'"},
        Case{"bad_csv_column.toml", 3, "reference.path", "did you mean 'position_m'?"},
        Case{"unreadable_csv.toml", 3, "reference.path", "it is a directory"},
        Case{"csv_without_path.toml", 1, "disturbance.path", "needs path = \"FILE.csv\""},
        Case{"substep_bounds_reversed.toml", 3, "simulation.max_plant_substeps",
             "must be >= plant_substeps (8)"},
        Case{"controller_and_open_loop.toml", 4, "open_loop", "not both"},
        Case{"disturbance_window_reversed.toml", 5, "disturbance.off_s", "must exceed on_s"},
        Case{"sensor_range_empty.toml", 1, "sensors.position.max_value", "must exceed min_value"},
        Case{"sensor_offset_beyond_span.toml", 4, "sensors.pressure1.offset",
             "must not exceed the channel's span max_value - min_value = 2e+07"},
        // Rules a constructor checks (Pid, Abc, RandomForce::make, MultiSineReference::make),
        // read by the loader from the same validate(): file:line:key, never the scenario name.
        Case{"pid_tracking_faster_than_period.toml", 7, "controller.tracking_time_constant_s",
             "must be >= the control period simulation.control_period_s = 0.002 s"},
        Case{"abc_gain_ratio_reversed.toml", 4, "controller.max_input_gain_ratio",
             "must be >= min_input_gain_ratio"},
        Case{"abc_gain_box_excludes_nominal.toml", 3, "controller.min_input_gain_ratio",
             "must contain 1 (the nominal input gain)"},
        Case{"random_force_window_after_run.toml", 6, "disturbance.on_s",
             "has no part inside the run [0, duration_s = 2] s"},
        Case{"multisine_zero_peak.toml", 3, "reference.peak_amplitude_m",
             "must be a finite value in (0, 10] m"},
        Case{"multisine_too_many_components.toml", 3, "reference.components",
             "must be an integer in [1, 64]"},
        Case{"random_force_too_many_components.toml", 3, "disturbance.components",
             "must be an integer in [1, 256]"}));

TEST(MalformedConfigFile, MissingFileIsAnInputErrorNamingIt) {
  const auto path = testing::io_data("does_not_exist.toml");
  try {
    (void)load_scenario(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.toml: cannot read scenario file: no such "
                                          "file"),
              std::string::npos)
        << e.what();
  }
}

TEST(MalformedConfigFile, UnknownBuiltinNameSuggestsTheNearestOne) {
  try {
    (void)resolve_scenario("nominl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'nominal'?"), std::string::npos)
        << e.what();
  }
}

TEST(MalformedConfigFile, UnknownControllerOverrideListsTheKnownTypes) {
  sim::Scenario scenario;
  try {
    override_controller(scenario, "pdi");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("valid: proportional"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hydrosteer::io
