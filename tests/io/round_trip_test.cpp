// Every configurable field survives TOML: each field of every table (and of every `kind` and
// controller `type`) is set to a non-default admissible value, written with scenario_to_toml,
// read back with parse_scenario, and compared field by field through the same Describe<> rows.
#include <cmath>
#include <string>
#include <tuple>
#include <variant>

#include <gtest/gtest.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/scenario_tables.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

/// A value other than `value` inside `bounds` (the first candidate that qualifies).
double perturbed(double value, const Bounds& bounds) {
  const double candidates[] = {value * 1.01, value * 0.99, value + 1e-3, value - 1e-3,
                               0.5 * (bounds.lower + bounds.upper)};
  for (const double c : candidates) {
    if (std::isfinite(c) && c != value && bounds.contains(c)) return c;
  }
  ADD_FAILURE() << "no perturbation found for " << value << " in " << bounds.describe();
  return value;
}

/// Sets every field of `object` to a different admissible value (strings: `text_for(key)`).
template <class S, class TextFor>
void perturb(S& object, TextFor text_for) {
  for_each_field<S>([&](const auto& row) {
    auto& value = object.*(row.member);
    using V = std::decay_t<decltype(value)>;
    if constexpr (requires { row.names; }) {
      value = static_cast<V>((static_cast<std::size_t>(value) + 1) % row.names.size());
    } else if constexpr (std::is_same_v<V, double>) {
      value = perturbed(value, row.bounds);
    } else if constexpr (std::is_same_v<V, bool>) {
      value = !value;
    } else if constexpr (std::is_same_v<V, std::string>) {
      value = text_for(row.key);
    } else {
      value = value < row.upper ? static_cast<V>(value + 1) : static_cast<V>(value - 1);
    }
  });
}

template <class S>
void expect_equal(const S& expected, const S& actual, const std::string& where) {
  for_each_field<S>([&](const auto& row) {
    EXPECT_TRUE(expected.*(row.member) == actual.*(row.member)) << where << "." << row.key;
  });
}

// No time column: the perturbed sample_period_s must not contradict the file.
const std::string kCsv = testing::io_data("positions_only.csv").string();

std::string text_for(std::string_view key) {
  if (key == "path") return kCsv;
  if (key == "column") return "position_m";  // the column that file has
  return "changed " + std::string(key);
}

/// Calls f(object, path) for every struct with fixed keys that sim::tables::scenario_tables()
/// reaches through its (non-optional) tables; variants have their own tests below, the
/// optional design plant too. Walking the description means a new table is tested unasked.
template <class Owner, class Nodes, class F>
void each_fixed_table(Owner& owner, const Nodes& nodes, const std::string& prefix, F&& f) {
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    const std::string path = sim::tables::join(prefix, node.name);
    if constexpr (Node::kind == sim::tables::NodeKind::fields) {
      f(node.get(owner), path);
    } else if constexpr (Node::kind == sim::tables::NodeKind::group) {
      each_fixed_table(node.get(owner), node.children, path, f);
    }
  });
}

/// The same for two scenarios side by side: f(object_of_a, object_of_b, path).
template <class Owner, class Nodes, class F>
void each_fixed_table_pair(const Owner& a, const Owner& b, const Nodes& nodes,
                           const std::string& prefix, F&& f) {
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    const std::string path = sim::tables::join(prefix, node.name);
    if constexpr (Node::kind == sim::tables::NodeKind::fields) {
      f(node.get(a), node.get(b), path);
    } else if constexpr (Node::kind == sim::tables::NodeKind::group) {
      each_fixed_table_pair(node.get(a), node.get(b), node.children, path, f);
    }
  });
}

/// A scenario with every field of the fixed tables perturbed, cross-field rules still met.
sim::Scenario perturbed_scenario() {
  sim::Scenario s;
  int tables = 0;
  each_fixed_table(s, sim::tables::scenario_tables(), "", [&](auto& object, const std::string&) {
    perturb(object, text_for);
    ++tables;
  });
  EXPECT_EQ(tables, 12);  // scenario, 4 plant, sensors + 3 channels, actuator, simulation, window
  // Cross-field rules a field-by-field perturbation cannot know about:
  s.simulation.duration_s = 100.0 * s.simulation.control_period_s;  // whole periods
  s.disturbance.on_s = 1.0;   // a finite window (the default is "always")
  s.disturbance.off_s = 2.0;
  EXPECT_TRUE(sim::validate(s).empty()) << sim::validate(s).front().message;
  return s;
}

sim::Scenario round_trip(const sim::Scenario& s) {
  return parse_scenario(scenario_to_toml(s), "round_trip.toml");
}

void expect_fixed_tables_equal(const sim::Scenario& a, const sim::Scenario& b) {
  each_fixed_table_pair(a, b, sim::tables::scenario_tables(), "",
                        [](const auto& x, const auto& y, const std::string& path) {
                          expect_equal(x, y, path);
                        });
}

TEST(ConfigRoundTrip, EveryFixedTableFieldSurvives) {
  const sim::Scenario s = perturbed_scenario();
  const sim::Scenario back = round_trip(s);
  expect_fixed_tables_equal(s, back);
}

/// Runs `check(index_constant)` for every alternative index of Variant.
template <class Variant, class F>
void each_alternative(F&& check) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (check(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
}

TEST(ConfigRoundTrip, EveryReferenceKindAndItsFieldsSurvive) {
  each_alternative<sim::ReferenceSpec>([](auto index) {
    using Alt = std::variant_alternative_t<decltype(index)::value, sim::ReferenceSpec>;
    sim::Scenario s = perturbed_scenario();
    Alt alt{};
    perturb(alt, text_for);
    if constexpr (std::is_same_v<Alt, sim::MultiSineSpec>) {
      alt.max_frequency_Hz = 2.0 * alt.min_frequency_Hz + 1.0;  // keep the band ordered
    }
    s.reference = alt;
    const sim::Scenario back = round_trip(s);
    ASSERT_TRUE(std::holds_alternative<Alt>(back.reference)) << variant_name<Alt>();
    expect_equal(alt, std::get<Alt>(back.reference), "reference." + std::string(variant_name<Alt>()));
  });
}

TEST(ConfigRoundTrip, EveryDisturbanceKindAndItsFieldsSurvive) {
  using Profile = decltype(sim::DisturbanceSpec{}.profile);
  each_alternative<Profile>([](auto index) {
    using Alt = std::variant_alternative_t<decltype(index)::value, Profile>;
    sim::Scenario s = perturbed_scenario();
    Alt alt{};
    perturb(alt, text_for);
    if constexpr (requires { alt.max_frequency_Hz; }) {
      alt.max_frequency_Hz = 2.0 * alt.min_frequency_Hz + 1.0;
    }
    if constexpr (requires { alt.column; }) alt.column = "position_m";
    if constexpr (std::is_same_v<Alt, sim::RandomForceSpec>) {
      // A random force needs part of its window inside the (short) run.
      s.disturbance.on_s = 0.25 * s.simulation.duration_s;
    }
    s.disturbance.profile = alt;
    const sim::Scenario back = round_trip(s);
    ASSERT_TRUE(std::holds_alternative<Alt>(back.disturbance.profile)) << variant_name<Alt>();
    expect_equal(alt, std::get<Alt>(back.disturbance.profile),
                 "disturbance." + std::string(variant_name<Alt>()));
    expect_equal(s.disturbance, back.disturbance, "disturbance window");
  });
}

TEST(ConfigRoundTrip, EveryControllerTypeAndItsGainsSurvive) {
  each_alternative<control::ControllerConfig>([](auto index) {
    using Alt = std::variant_alternative_t<decltype(index)::value, control::ControllerConfig>;
    sim::Scenario s = perturbed_scenario();
    Alt gains{};
    perturb(gains, text_for);
    s.controller = gains;
    const sim::Scenario back = round_trip(s);
    ASSERT_TRUE(std::holds_alternative<Alt>(back.controller)) << variant_name<Alt>();
    expect_equal(gains, std::get<Alt>(back.controller),
                 "controller." + std::string(variant_name<Alt>()));
  });
}

TEST(ConfigRoundTrip, OpenLoopProfileSurvives) {
  sim::Scenario s = perturbed_scenario();
  s.open_loop = true;
  s.open_loop_input.voltage = sim::RampReference{0.5, 0.25, -1.0};
  const sim::Scenario back = round_trip(s);
  EXPECT_TRUE(back.open_loop);
  ASSERT_TRUE(std::holds_alternative<sim::RampReference>(back.open_loop_input.voltage));
  expect_equal(std::get<sim::RampReference>(s.open_loop_input.voltage),
               std::get<sim::RampReference>(back.open_loop_input.voltage), "open_loop");
}

TEST(ConfigRoundTrip, DesignPlantSurvivesAndIsAbsentUnlessStated) {
  sim::Scenario s = perturbed_scenario();
  EXPECT_FALSE(round_trip(s).design_plant.has_value());
  model::PlantParameters design = s.plant;
  design.load.mass_kg = 0.5 * s.plant.load.mass_kg;
  design.fluid.bulk_modulus_Pa = 0.9 * s.plant.fluid.bulk_modulus_Pa;
  s.design_plant = design;
  const sim::Scenario back = round_trip(s);
  ASSERT_TRUE(back.design_plant.has_value());
  EXPECT_EQ(back.design_plant->load.mass_kg, design.load.mass_kg);
  EXPECT_EQ(back.design_plant->fluid.bulk_modulus_Pa, design.fluid.bulk_modulus_Pa);
  EXPECT_EQ(back.plant.load.mass_kg, s.plant.load.mass_kg);
}

TEST(ConfigDesignPlant, AbsentIsTheTruePlantAndOmittedKeysTakeThePlantValues) {
  const sim::Scenario absent = parse_scenario("[plant.load]\nmass_kg = 120.0\n", "a.toml");
  EXPECT_FALSE(absent.design_plant.has_value());
  EXPECT_EQ(sim::design_plant(absent).load.mass_kg, 120.0);
  const sim::Scenario stated = parse_scenario(
      "[plant.load]\nmass_kg = 120.0\nviscous_damping_N_s_per_m = 4000.0\n"
      "[plant.fluid]\nsupply_pressure_Pa = 12.0e6\n"
      "[controller]\ntype = \"abc\"\n[controller.design_plant.load]\nmass_kg = 100.0\n",
      "b.toml");
  ASSERT_TRUE(stated.design_plant.has_value());
  EXPECT_EQ(stated.design_plant->load.mass_kg, 100.0);
  EXPECT_EQ(stated.plant.load.mass_kg, 120.0);
  // Everything not stated is the [plant] value, not the built-in default.
  EXPECT_EQ(stated.design_plant->load.viscous_damping_N_s_per_m, 4000.0);
  EXPECT_EQ(stated.design_plant->fluid.supply_pressure_Pa, 12.0e6);
}

TEST(ConfigDesignPlant, ErrorsNameFileLineAndKey) {
  const auto message = [](const std::string& text) {
    try {
      (void)parse_scenario(text, "d.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("[controller]\n[controller.design_plant.load]\nmas_kg = 1.0\n")
                .find("d.toml:3:1: controller.design_plant.load.mas_kg: unknown key; did you "
                      "mean 'mass_kg'?"),
            std::string::npos);
  EXPECT_NE(message("[controller]\n[controller.design_plant.load]\nmass_kg = -1.0\n")
                .find("d.toml:3:11: controller.design_plant.load.mass_kg: -1 is out of range"),
            std::string::npos);
  EXPECT_NE(message("[controller]\n[controller.design_plant.cylinder]\nstroke_m = 0.5\n")
                .find("d.toml:3:1: controller.design_plant.cylinder.stroke_m: must be below"),
            std::string::npos)
      << message("[controller]\n[controller.design_plant.cylinder]\nstroke_m = 0.5\n");
  EXPECT_NE(message("[controller]\ndesign_plant = 3\n")
                .find("d.toml:2:16: controller.design_plant: expected a table"),
            std::string::npos)
      << message("[controller]\ndesign_plant = 3\n");
}

TEST(ConfigDefaults, AnEmptyFileIsTheBuiltinNominalScenario) {
  sim::Scenario empty = parse_scenario("", "empty.toml");
  const sim::Scenario nominal = builtin_scenario("nominal");
  EXPECT_EQ(empty.name, nominal.name);
  empty.description = nominal.description;  // the built-in one says what it is
  expect_fixed_tables_equal(empty, nominal);
  EXPECT_FALSE(empty.open_loop);
  EXPECT_TRUE(std::holds_alternative<control::ProportionalGains>(empty.controller));
}

TEST(ConfigFiles, ShippedScenariosEqualTheBuiltins) {
  for (const auto name : builtin_scenario_names()) {
    const auto file = testing::source_dir() / "scenarios" / (std::string(name) + ".toml");
    const sim::Scenario loaded = load_scenario(file);
    const sim::Scenario builtin = builtin_scenario(name);
    expect_fixed_tables_equal(loaded, builtin);
    EXPECT_EQ(loaded.open_loop, builtin.open_loop) << name;
    EXPECT_EQ(scenario_to_toml(loaded), scenario_to_toml(builtin)) << name;
  }
}

}  // namespace
}  // namespace hydrosteer::io
