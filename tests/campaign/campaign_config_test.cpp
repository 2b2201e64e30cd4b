// Campaign files (io/campaign_config.hpp): what a valid file gives, that every refusal names
// file:line and the key, that the resolved copy reads back to the same campaign, and that
// sample_scenario sets the sampled values.
#include "hydrosteer/campaign/config.hpp"

#include <cmath>
#include <fstream>
#include <string>
#include <variant>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::campaign {
namespace {

const char* const kSource = "study.toml";

/// Gains compared through every key's exact spelling (the structs have no operator==).
std::string gains_text(const control::ControllerConfig& config) {
  sim::Scenario s;
  s.controller = config;
  return io::scenario_to_toml(s);
}

/// A small valid campaign on the built-in nominal rig; `extra` is appended.
std::string campaign_text(const std::string& extra = "") {
  return R"([campaign]
name = "study"
scenario = "paper_4_2_1_no_disturbance"
runs = 8
seed = 42

[[controllers]]
label = "ABSMC-DO"
type = "absmc-do"

[[controllers]]
type = "pid"
gains = { proportional_V_per_m = 2000.0, integral_V_per_m_s = 100.0 }

[parameters."plant.load.mass_kg"]
distribution = "uniform"
lower = 0.8
upper = 1.2
relative = true

[parameters.plant.fluid.bulk_modulus_Pa]
distribution = "truncated_normal"
mean = 7.0e8
std_dev = 0.5e8
lower = 5.0e8
upper = 9.0e8
)" + extra;
}

Campaign parse(const std::string& text) {
  return parse_campaign(text, kSource, testing::source_dir() / "scenarios" / "campaigns");
}

TEST(CampaignConfig, LoadsTheSamplingPlanControllersAndDefaults) {
  const Campaign c = parse(campaign_text());
  EXPECT_EQ(c.name, "study");
  EXPECT_EQ(c.base.name, "paper_4_2_1_no_disturbance");
  ASSERT_EQ(c.controllers.size(), 2u);
  EXPECT_EQ(c.controllers[0].label, "ABSMC-DO");
  EXPECT_EQ(c.controllers[1].label, "pid");  // the type when no label is given
  EXPECT_EQ(std::get<control::PidGains>(c.controllers[1].config).proportional_V_per_m, 2000.0);
  EXPECT_EQ(c.plan.draws, 8u);
  EXPECT_EQ(c.plan.seed, 42u);
  EXPECT_EQ(c.plan.method, campaign::SamplingMethod::monte_carlo);
  EXPECT_EQ(c.run_count(), 16u);
  ASSERT_EQ(c.plan.random.size(), 2u);
  // In the order of their keys (TOML tables are unordered), dotted or quoted alike.
  EXPECT_EQ(c.plan.random[0].key, "plant.fluid.bulk_modulus_Pa");
  EXPECT_EQ(c.plan.random[1].key, "plant.load.mass_kg");
  // relative = true: the factors times the base value (100 kg), stored absolute.
  EXPECT_DOUBLE_EQ(c.plan.random[1].distribution.lower, 80.0);
  EXPECT_DOUBLE_EQ(c.plan.random[1].distribution.upper, 120.0);
  ASSERT_EQ(c.fields.size(), 2u);
  EXPECT_EQ(c.fields[0].unit, "Pa");
  EXPECT_EQ(c.fields[1].unit, "kg");
  EXPECT_EQ(c.transient_s, 0.5);
  EXPECT_TRUE(c.reseed_noise);
  EXPECT_EQ(c.metrics.size(), campaign::metric_columns().size());
  const Campaign override = parse_campaign(campaign_text(), kSource, ".", {.draws = 3});
  EXPECT_EQ(override.plan.draws, 3u);
}

TEST(CampaignConfig, ResolvedTomlReadsBackToTheSameCampaign) {
  const Campaign c = parse(campaign_text(R"(
[grid."plant.valve.damping_ratio"]
start = 0.5
stop = 0.9
count = 3

[store]
metrics = ["after_transient_rmse_m", "whole_run_peak_abs_error_m"]
)"));
  // Parsed from elsewhere (no file next to it: everything is inline).
  const Campaign back = parse_campaign(c.resolved_toml, "resolved", "/");
  EXPECT_EQ(back.resolved_toml, c.resolved_toml);
  EXPECT_EQ(io::scenario_to_toml(back.base), io::scenario_to_toml(c.base));
  ASSERT_EQ(back.controllers.size(), c.controllers.size());
  for (std::size_t i = 0; i < c.controllers.size(); ++i) {
    EXPECT_EQ(back.controllers[i].label, c.controllers[i].label);
    EXPECT_EQ(gains_text(back.controllers[i].config), gains_text(c.controllers[i].config)) << i;
  }
  EXPECT_EQ(back.plan.parameter_keys(), c.plan.parameter_keys());
  EXPECT_EQ(back.plan.sample_count(), c.plan.sample_count());
  EXPECT_EQ(back.run_count(), c.run_count());
  ASSERT_EQ(back.metrics.size(), 2u);
  EXPECT_EQ(back.metrics[0].name, "whole_run_peak_abs_error_m");  // metric_columns() order
  std::vector<double> a(c.fields.size());
  std::vector<double> b(c.fields.size());
  for (std::size_t i = 0; i < c.plan.sample_count(); ++i) {
    c.plan.sample(i, a);
    back.plan.sample(i, b);
    ASSERT_EQ(a, b) << i;  // bit-identical: every double written in full
    EXPECT_EQ(io::scenario_to_toml(sample_scenario(back, i)), io::scenario_to_toml(sample_scenario(c, i)));
  }
}

TEST(CampaignConfig, ResolvedTomlKeepsACsvReferenceAndAGainsFileLoadable) {
  testing::TempDir dir;
  const auto scenarios = testing::source_dir() / "scenarios";
  {
    std::ofstream gains(dir.path() / "gains.json");
    gains << R"({"controllers": [{"type": "pid", "proportional_V_per_m": 1500.0}]})";
    std::ofstream campaign(dir.path() / "c.toml");
    campaign << "[campaign]\nscenario = \"" << (scenarios / "paper_4_2_4_prototype.toml").string()
             << "\"\nruns = 2\n[[controllers]]\ntype = \"pid\"\ngains = \"gains.json\"\n";
  }
  const Campaign c = load_campaign(dir.path() / "c.toml");
  EXPECT_EQ(c.controllers[0].gains_file, (dir.path() / "gains.json").string());
  EXPECT_EQ(std::get<control::PidGains>(c.controllers[0].config).proportional_V_per_m, 1500.0);
  std::filesystem::remove(dir.path() / "gains.json");  // replay needs neither file
  const Campaign back = parse_campaign(c.resolved_toml, "resolved", "/tmp");
  EXPECT_EQ(back.controllers[0].gains_file, c.controllers[0].gains_file);  // recorded
  EXPECT_EQ(gains_text(back.controllers[0].config), gains_text(c.controllers[0].config));
  EXPECT_TRUE(back.inputs.force.has_value());  // the cutting-load CSV, by its absolute path
  EXPECT_EQ(back.resolved_toml, c.resolved_toml);
}

TEST(CampaignConfig, SampleScenarioSetsTheSampledValuesAndReseedsTheNoise) {
  const Campaign c = parse(campaign_text(R"(
[grid."sensors.pressure1.offset"]
values = [-1.0e5, 0.0, 1.0e5]
)"));
  ASSERT_EQ(c.plan.sample_count(), 24u);
  std::vector<double> values(3);
  for (const std::size_t i : {0u, 9u, 23u}) {
    const sim::Scenario s = sample_scenario(c, i);
    c.plan.sample(i, values);
    EXPECT_EQ(s.sensors.pressure1.offset, values[0]);
    EXPECT_EQ(s.sensors.pressure1.offset, (i / 8 == 0 ? -1.0e5 : i / 8 == 1 ? 0.0 : 1.0e5));
    EXPECT_EQ(s.plant.fluid.bulk_modulus_Pa, values[1]);
    EXPECT_EQ(s.plant.load.mass_kg, values[2]);
    EXPECT_GE(s.plant.load.mass_kg, 80.0);
    EXPECT_LE(s.plant.load.mass_kg, 120.0);
    EXPECT_NE(s.sensors.seed, c.base.sensors.seed);
    // The task stays the same: the multi-sine reference keeps its seed.
    EXPECT_EQ(std::get<sim::MultiSineSpec>(s.reference).seed,
              std::get<sim::MultiSineSpec>(c.base.reference).seed);
    EXPECT_TRUE(sim::validate(s).empty());
  }
  EXPECT_NE(sample_scenario(c, 0).sensors.seed, sample_scenario(c, 1).sensors.seed);
  const Campaign fixed = parse(campaign_text() + "");
  Campaign same_noise = fixed;
  same_noise.reseed_noise = false;
  EXPECT_EQ(sample_scenario(same_noise, 3).sensors.seed, fixed.base.sensors.seed);
}

TEST(CampaignConfig, RandomForceGetsItsOwnSeedStream) {
  const Campaign c = parse_campaign(R"([campaign]
scenario = "paper_4_2_3_external_disturbance"
runs = 2
[[controllers]]
type = "abc"
)",
                                    kSource);
  const sim::Scenario s = sample_scenario(c, 1);
  const auto& force = std::get<sim::RandomForceSpec>(s.disturbance.profile);
  EXPECT_NE(force.seed, std::get<sim::RandomForceSpec>(c.base.disturbance.profile).seed);
  EXPECT_NE(force.seed, s.sensors.seed);
  EXPECT_LE(force.seed, sim::limits::kMaxSeed);
}

struct BadCase {
  const char* name;
  std::string text;
  unsigned line;
  const char* key;
  const char* expected;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadCampaign : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadCampaign, NamesFileLineKeyAndWhatIsValid) {
  const BadCase& c = GetParam();
  try {
    (void)parse(c.text);
    FAIL() << c.name << " was accepted";
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.where().file, kSource) << what;
    EXPECT_EQ(e.where().line, c.line) << what;
    EXPECT_EQ(e.key(), c.key) << what;
    EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    EXPECT_EQ(what.rfind(std::string(kSource) + ":" + std::to_string(c.line), 0), 0u) << what;
  }
}

// Lines: campaign_text() has 26 lines; an appended table starts on line 27.
INSTANTIATE_TEST_SUITE_P(
    Io, BadCampaign,
    ::testing::Values(
        BadCase{"unknown_top_level", campaign_text("[grids.x]\nvalues = [1.0]\n"), 27, "grids",
                "did you mean 'grid'?"},
        BadCase{"unknown_campaign_key", "[campaign]\nscenario = \"nominal\"\nrun = 3\n", 3,
                "campaign.run", "did you mean 'runs'?"},
        BadCase{"runs_wrong_type", "[campaign]\nscenario = \"nominal\"\nruns = \"many\"\n", 3,
                "campaign.runs", "expected an integer"},
        BadCase{"unknown_method",
                "[campaign]\nscenario = \"nominal\"\nmethod = \"latin_hypercub\"\n", 3,
                "campaign.method", "did you mean 'latin_hypercube'?"},
        BadCase{"unknown_scenario", "[campaign]\nscenario = \"paper_4_2_1\"\n", 2,
                "campaign.scenario", "built-in scenarios"},
        BadCase{"no_controllers", "[campaign]\nscenario = \"nominal\"\n", 1, "controllers",
                "at least one [[controllers]]"},
        BadCase{"unknown_controller_type",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"absmc\"\n", 4,
                "controllers[0].type", "valid: proportional, pid, abc, absmc-do"},
        BadCase{"duplicate_label",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "[[controllers]]\ntype = \"pid\"\n",
                6, "controllers[1].type", "label 'pid' is given twice"},
        BadCase{"unknown_gain",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "gains = { proportional_V_per = 1.0 }\n",
                5, "controllers[0].gains.proportional_V_per",
                "did you mean 'proportional_V_per_m'?"},
        BadCase{"missing_gains_file",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "gains = \"no_such_gains.json\"\n",
                5, "controllers[0].gains", "no_such_gains.json"},
        BadCase{"unknown_parameter_key",
                campaign_text("[parameters.\"plant.load.mas_kg\"]\ndistribution = \"uniform\"\n"
                              "lower = 90.0\nupper = 110.0\n"),
                27, "parameters.plant.load.mas_kg", "did you mean 'plant.load.mass_kg'?"},
        BadCase{"integer_key",
                campaign_text("[parameters.\"simulation.plant_substeps\"]\n"
                              "distribution = \"uniform\"\nlower = 2.0\nupper = 4.0\n"),
                27, "parameters.simulation.plant_substeps", "an integer key"},
        BadCase{"unselected_alternative",
                campaign_text("[parameters.\"reference.amplitude_m\"]\n"
                              "distribution = \"uniform\"\nlower = 0.01\nupper = 0.02\n"),
                27, "parameters.reference.amplitude_m", "resolves only when the base scenario"},
        BadCase{"unknown_distribution",
                campaign_text("[parameters.\"plant.load.viscous_damping_N_s_per_m\"]\n"
                              "distribution = \"gaussian\"\n"),
                28, "parameters.plant.load.viscous_damping_N_s_per_m.distribution",
                "valid: normal"},
        BadCase{"normal_on_a_mass",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "[parameters.\"plant.load.mass_kg\"]\ndistribution = \"normal\"\n"
                "mean = 100.0\nstd_dev = 10.0\n",
                6, "parameters.plant.load.mass_kg.distribution", "use truncated_normal"},
        BadCase{"uniform_reaching_a_negative_mass",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "[parameters.\"plant.load.mass_kg\"]\ndistribution = \"uniform\"\n"
                "lower = -10.0\nupper = 110.0\n",
                7, "parameters.plant.load.mass_kg.lower", "leaves plant.load.mass_kg's"},
        BadCase{"inverted_bounds",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "[parameters.\"plant.load.mass_kg\"]\ndistribution = \"uniform\"\n"
                "lower = 120.0\nupper = 80.0\n",
                8, "parameters.plant.load.mass_kg.upper", "empty or inverted"},
        BadCase{"zero_std_dev",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "[parameters.\"plant.load.mass_kg\"]\ndistribution = \"truncated_normal\"\n"
                "mean = 100.0\nstd_dev = 0.0\nlower = 80.0\nupper = 120.0\n",
                8, "parameters.plant.load.mass_kg.std_dev", "must be > 0"},
        BadCase{"log_uniform_from_zero",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "[parameters.\"plant.load.stiffness_N_per_m\"]\ndistribution = \"log_uniform\"\n"
                "lower = 0.0\nupper = 1.0e5\n",
                7, "parameters.plant.load.stiffness_N_per_m.lower", "needs lower > 0"},
        BadCase{"relative_on_zero",
                "[campaign]\nscenario = \"nominal\"\n[[controllers]]\ntype = \"pid\"\n"
                "[parameters.\"plant.load.coulomb_friction_N\"]\ndistribution = \"uniform\"\n"
                "lower = 0.8\nupper = 1.2\nrelative = true\n",
                9, "parameters.plant.load.coulomb_friction_N.relative", "non-zero base value"},
        BadCase{"empty_grid",
                campaign_text("[grid.\"plant.valve.damping_ratio\"]\nvalues = []\n"),  28,
                "grid.plant.valve.damping_ratio.values", "the grid axis is empty"},
        BadCase{"grid_value_out_of_bounds",
                campaign_text("[grid.\"plant.valve.damping_ratio\"]\nvalues = [0.5, -0.1]\n"),
                28, "grid.plant.valve.damping_ratio.values", "is outside"},
        BadCase{"grid_value_twice",
                campaign_text("[grid.\"plant.valve.damping_ratio\"]\nvalues = [0.5, 0.7, 0.5]\n"),
                28, "grid.plant.valve.damping_ratio.values", "value 0.5 appears twice"},
        BadCase{"key_in_grid_and_parameters",
                campaign_text("[grid.\"plant.load.mass_kg\"]\nvalues = [90.0, 110.0]\n"), 15,
                "parameters.plant.load.mass_kg", "both a grid axis and a random parameter"},
        BadCase{"duplicate_key",
                campaign_text("[parameters.plant.load.mass_kg]\ndistribution = \"uniform\"\n"
                              "lower = 90.0\nupper = 110.0\n"),
                27, "parameters.plant.load.mass_kg", "is given twice"},
        BadCase{"unknown_metric",
                campaign_text("[store]\nmetrics = [\"after_transient_rmse_mm\"]\n"),  28,
                "store.metrics", "did you mean 'after_transient_rmse_m'?"},
        BadCase{"too_many_runs",
                campaign_text("[grid.\"plant.valve.damping_ratio\"]\nstart = 0.1\nstop = 0.9\n"
                              "count = 100003\n[grid.\"plant.load.viscous_damping_N_s_per_m\"]\n"
                              "start = 1000.0\nstop = 9000.0\ncount = 1001\n"),
                // Issue 22 item 12: the exact product, not "= 1.602e+09 runs".
                27, "grid", "100103003 grid point(s) x 8 draw(s) ([campaign] runs) x 2 "
                "controller(s) = 1601648048 runs: more than the 100000000 a campaign may hold"},
        BadCase{"transient_beyond_run",
                "[campaign]\nscenario = \"nominal\"\ntransient_s = 6.0\n[[controllers]]\n"
                "type = \"pid\"\n",
                3, "campaign.transient_s", "must lie in [0, simulation.duration_s = 6 s)"},
        BadCase{"inline_scenario_error",
                "[campaign]\nruns = 2\n[scenario.plant.load]\nmass_kg = -1.0\n"
                "[[controllers]]\ntype = \"pid\"\n",
                4, "scenario.plant.load.mass_kg", "must be a finite value in (0, inf) kg"},
        BadCase{"scenario_twice",
                "[campaign]\nscenario = \"nominal\"\n[scenario.plant.load]\nmass_kg = 90.0\n"
                "[[controllers]]\ntype = \"pid\"\n",
                2, "campaign.scenario", "not both"}));

std::string refusal(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CampaignConfig, RefusesWhatTheSizesImplyTogether) {
  // 1e6 runs of 1e7 control periods (1e4 s at 1 ms): 1e13 periods, above 1e12.
  const std::string long_runs = refusal(
      "[campaign]\nruns = 1000000\n[scenario.simulation]\nduration_s = 10000.0\n"
      "[[controllers]]\ntype = \"pid\"\n");
  EXPECT_EQ(long_runs.rfind("study.toml:2", 0), 0u) << long_runs;
  EXPECT_NE(long_runs.find("1e+13 periods, above the 1e+12"), std::string::npos) << long_runs;
  // 1e8 runs (the limit) storing every metric and ~80 one-value grid axes (every numeric key
  // of a scenario with a design plant, at its base value): ~100 GiB of database, above 64 GiB.
  sim::Scenario base;
  base.design_plant = base.plant;
  std::string text = "[campaign]\nruns = 100000000\n[scenario.controller.design_plant.load]\n"
                     "mass_kg = 100.0\n[[controllers]]\ntype = \"pid\"\n";
  int axes = 0;
  for (const auto& key : sim::scenario_field_keys(base)) {
    const double value = sim::find_scenario_field(base, key).ref(base);
    if (!std::isfinite(value)) continue;  // disturbance.on_s = -inf: "always on"
    text += fmt::format("[grid.\"{}\"]\nvalues = [{:.17g}]\n", key, value);
    ++axes;
  }
  ASSERT_GT(axes, 70);
  const std::string big = refusal(text);
  EXPECT_NE(big.find("GiB, above the 64 GiB a campaign may write"), std::string::npos) << big;
  EXPECT_NE(big.find("= 100000000 runs of 109 columns"), std::string::npos) << big;
}

TEST(CampaignConfig, InlineScenarioSelectsTheDynamicValve) {
  const Campaign c = parse_campaign(R"([campaign]
runs = 4
[scenario.plant.valve]
dynamics = "second_order"
[[controllers]]
type = "absmc-do"
[grid."plant.valve.natural_frequency_rad_per_s"]
start = 50.0
stop = 600.0
count = 5
spacing = "log"
)",
                                    kSource);
  EXPECT_EQ(c.base.plant.valve.dynamics, model::ValveDynamics::kSecondOrder);
  ASSERT_EQ(c.plan.grid.size(), 1u);
  const auto& v = c.plan.grid[0].values;
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v.front(), 50.0);
  EXPECT_EQ(v.back(), 600.0);
  EXPECT_NEAR(v[2], std::sqrt(50.0 * 600.0), 1e-9);
  EXPECT_EQ(c.run_count(), 20u);
}

TEST(CampaignConfig, AlsoScalesMovesKeysByTheSampledFactor) {
  // Friction drawn as a factor of the base: the breakaway friction takes the same factor of
  // its own base value (the pair keeps its ratio, so breakaway >= Coulomb holds for every
  // draw), and the resolved copy keeps the link.
  const Campaign c = parse_campaign(R"([campaign]
scenario = "realistic_4_2_1_no_disturbance"
runs = 16
seed = 3
[[controllers]]
type = "pid"
[parameters."plant.load.coulomb_friction_N"]
distribution = "uniform"
lower = 0.0
upper = 2.0
relative = true
also_scales = ["plant.load.static_friction_N"]
)",
                                    kSource);
  ASSERT_EQ(c.followers.size(), 1u);
  EXPECT_EQ(c.followers[0].field.key, "plant.load.static_friction_N");
  EXPECT_DOUBLE_EQ(c.followers[0].ratio, 450.0 / 300.0);
  for (std::size_t i = 0; i < c.plan.sample_count(); ++i) {
    const sim::Scenario s = sample_scenario(c, i);
    EXPECT_DOUBLE_EQ(s.plant.load.static_friction_N, 1.5 * s.plant.load.coulomb_friction_N) << i;
    EXPECT_TRUE(sim::validate(s).empty()) << i;
  }
  EXPECT_NE(c.resolved_toml.find("also_scales = [ 'plant.load.static_friction_N' ]"),
            std::string::npos)
      << c.resolved_toml;
  const Campaign back = parse_campaign(c.resolved_toml, "resolved", "/");
  EXPECT_EQ(back.resolved_toml, c.resolved_toml);
  EXPECT_EQ(sample_scenario(back, 5).plant.load.static_friction_N,
            sample_scenario(c, 5).plant.load.static_friction_N);
}

TEST(CampaignConfig, AlsoScalesRefusesAFollowerThatLeavesItsBoundsOrIsSampled) {
  const std::string head = R"([campaign]
scenario = "realistic_4_2_1_no_disturbance"
[[controllers]]
type = "pid"
)";
  const auto refused = [&](const std::string& text, const std::string& expected) {
    try {
      (void)parse_campaign(head + text, kSource);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  // Mass follows the damping's factor down to zero mass: outside its bounds (0, inf).
  refused(R"([parameters."plant.load.viscous_damping_N_s_per_m"]
distribution = "uniform"
lower = 0.0
upper = 2.0
relative = true
also_scales = ["plant.load.mass_kg"]
)",
          "outside its admissible values");
  refused(R"([parameters."plant.load.coulomb_friction_N"]
distribution = "uniform"
lower = 0.5
upper = 2.0
relative = true
also_scales = ["plant.load.mass_kg"]
[parameters."plant.load.mass_kg"]
distribution = "uniform"
lower = 90.0
upper = 110.0
)",
          "is sampled itself");
  refused(R"([parameters."plant.load.coulomb_friction_N"]
distribution = "uniform"
lower = 0.0
upper = 2.0
relative = true
also_scales = ["plant.load.no_such_key"]
)",
          "no_such_key");
}

TEST(CampaignFiles, TheUncertaintySetDrawsWhatItsHeaderSays) {
  const Campaign c = load_campaign(testing::source_dir() / "scenarios" / "campaigns" /
                                   "realistic_uncertainty.toml");
  EXPECT_EQ(c.base.name, "realistic_uncertainty_base");
  EXPECT_EQ(c.plan.sample_count(), 24u);
  ASSERT_EQ(c.controllers.size(), 4u);
  double lowest_latency = 1.0, highest_latency = 0.0;
  for (std::size_t i = 0; i < c.plan.sample_count(); ++i) {
    const sim::Scenario s = sample_scenario(c, i);
    ASSERT_TRUE(sim::validate(s).empty()) << i;
    EXPECT_GE(s.plant.valve.natural_frequency_rad_per_s, 100.0);
    EXPECT_LE(s.plant.valve.natural_frequency_rad_per_s, 300.0);
    EXPECT_GE(s.actuator.delay_s, 0.0);
    EXPECT_LE(s.actuator.delay_s, 2.0e-3);
    EXPECT_EQ(s.sensors.position.delay_samples, 0);
    EXPECT_DOUBLE_EQ(s.plant.load.static_friction_N, 1.5 * s.plant.load.coulomb_friction_N);
    const double noise = s.sensors.position.noise_std / 3.0e-5;
    EXPECT_GE(noise, 1.0);
    EXPECT_LE(noise, 2.0);
    EXPECT_DOUBLE_EQ(s.sensors.pressure1.noise_std / 3.3e4, noise);
    lowest_latency = std::min(lowest_latency, s.actuator.delay_s);
    highest_latency = std::max(highest_latency, s.actuator.delay_s);
  }
  // A Latin hypercube of 24 draws covers the latency's range to within a stratum.
  EXPECT_LT(lowest_latency, 2.0e-3 / 24.0);
  EXPECT_GT(highest_latency, 2.0e-3 * 23.0 / 24.0);
}

TEST(CampaignFiles, EveryShippedCampaignLoads) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::source_dir() / "scenarios" / "campaigns")) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const Campaign c = load_campaign(entry.path());
    EXPECT_GT(c.run_count(), 0u);
    EXPECT_LE(c.run_count(), 5000u);  // an example runs in minutes
    const Campaign back = parse_campaign(c.resolved_toml, "resolved", "/");
    EXPECT_EQ(back.resolved_toml, c.resolved_toml);
    for (const std::size_t i : {std::size_t{0}, c.plan.sample_count() - 1}) {
      const auto errors = sim::validate(sample_scenario(c, i));
      EXPECT_TRUE(errors.empty()) << i << ": " << (errors.empty() ? "" : errors.front().key);
    }
  }
  EXPECT_GE(files, 2);
}

}  // namespace
}  // namespace hydrosteer::campaign
