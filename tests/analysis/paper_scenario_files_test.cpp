// The shipped scenarios/paper_*.toml files are the built-in paper scenarios, and the shipped
// cutting-load record is the generator's output: a file edited by hand (or a changed default)
// fails here.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "hydrosteer/analysis/cutting_load.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/scenario_toml.hpp"

namespace hydrosteer::analysis {
namespace {

std::filesystem::path scenario_dir() {
  const char* root = std::getenv("HYDROSTEER_SOURCE_DIR");
  return std::filesystem::path(root ? root : ".") / "scenarios";
}

TEST(PaperScenarioFiles, EachFileLoadsToTheBuiltInScenario) {
  const auto dir = scenario_dir();
  for (const PaperExperiment e : kPaperExperiments) {
    const auto file = dir / (std::string(scenario_name(e)) + ".toml");
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    const sim::Scenario loaded = io::load_scenario(file);
    // The loader resolves the CSV path against the file's directory.
    const sim::Scenario built = paper_scenario(e, (dir / kCuttingLoadFileName).string());
    EXPECT_EQ(io::scenario_to_toml(loaded), io::scenario_to_toml(built)) << file;
  }
}

TEST(PaperScenarioFiles, EachRealisticFileLoadsToTheBuiltInScenario) {
  const auto dir = scenario_dir();
  for (const PaperExperiment e : kPaperExperiments) {
    const auto file = dir / (std::string(realistic_scenario_name(e)) + ".toml");
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    const sim::Scenario loaded = io::load_scenario(file);
    const sim::Scenario built = realistic_scenario(e, (dir / kCuttingLoadFileName).string());
    EXPECT_EQ(io::scenario_to_toml(loaded), io::scenario_to_toml(built)) << file;
  }
}

TEST(PaperScenarioFiles, RealisticNamesResolveToTheBuiltInScenarios) {
  for (const PaperExperiment e :
       {PaperExperiment::kNoDisturbance, PaperExperiment::kUncertainParameters,
        PaperExperiment::kExternalDisturbance}) {
    const sim::Scenario resolved = io::builtin_scenario(realistic_scenario_name(e));
    EXPECT_EQ(io::scenario_to_toml(resolved), io::scenario_to_toml(realistic_scenario(e)));
  }
}

TEST(PaperScenarioFiles, ShippedCuttingLoadIsTheSeededSynthesis) {
  const auto shipped =
      io::read_csv_column(scenario_dir() / kCuttingLoadFileName, kCuttingLoadColumn);
  const auto generated = synthesise_cutting_load();
  EXPECT_EQ(shipped, generated.forces_N);  // shortest round-trip numbers: exact
}

}  // namespace
}  // namespace hydrosteer::analysis
