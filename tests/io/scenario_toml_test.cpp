// The TOML export (scenario_to_toml, how scenarios/paper_*.toml are made): shortest round-trip
// numbers, exact when read back, a comment with unit and meaning above every key, and the keys
// that differ from their defaults marked and listed at the top.
#include <charconv>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

std::vector<sim::Scenario> exported_scenarios() {
  std::vector<sim::Scenario> out = {sim::Scenario{}, builtin_scenario("nominal"),
                                    builtin_scenario("open_loop")};
  const auto cutting_load = testing::source_dir() / "scenarios" / analysis::kCuttingLoadFileName;
  for (const auto e : analysis::kPaperExperiments) {
    out.push_back(analysis::paper_scenario(e, cutting_load.string()));
  }
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// The value of a `key = value  # ...` line, or "" for comments, headers and blank lines.
std::string value_of(const std::string& line) {
  if (line.empty() || line.front() == '#' || line.front() == '[') return {};
  const auto eq = line.find(" = ");
  if (eq == std::string::npos) return {};
  std::string value = line.substr(eq + 3);
  if (value.front() == '"') return value;  // a string may hold "  # "
  if (const auto hash = value.find("  # "); hash != std::string::npos) value.resize(hash);
  return value;
}

/// The fewest significant digits (printf %.*g) that read back to `value`: an independent check
/// of "shortest", not the exporter's own std::to_chars.
int fewest_digits(double value) {
  for (int digits = 1; digits <= 17; ++digits) {
    char text[40];
    std::snprintf(text, sizeof text, "%.*g", digits, value);
    if (std::strtod(text, nullptr) == value) return digits;
  }
  return 17;
}

int significant_digits(const std::string& token) {
  std::string mantissa = token.substr(0, token.find_first_of("eE"));
  std::string digits;
  for (const char c : mantissa) {
    if (c >= '0' && c <= '9') digits += c;
  }
  const auto first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 1;  // zero
  digits = digits.substr(first);
  // Trailing zeros of an integer part ("4000.0", "120.0") are not significant either.
  const auto last = digits.find_last_not_of('0');
  return static_cast<int>(last + 1);
}

TEST(ScenarioToml, NumbersAreTheShortestThatReadBackExactly) {
  int floats = 0;
  for (const sim::Scenario& s : exported_scenarios()) {
    for (const std::string& line : lines_of(scenario_to_toml(s))) {
      const std::string value = value_of(line);
      if (value.empty() || value.front() == '"' || value == "true" || value == "false" ||
          value.find_first_of(".eE") == std::string::npos) {
        continue;  // strings, booleans, integers
      }
      double parsed = 0.0;
      const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), parsed);
      ASSERT_EQ(error, std::errc{}) << line;
      ASSERT_EQ(end, value.data() + value.size()) << line;
      EXPECT_EQ(significant_digits(value), fewest_digits(parsed)) << s.name << ": " << line;
      ++floats;
    }
  }
  EXPECT_GT(floats, 300);
  // The noise the shipped files used to carry (issue 13).
  const std::string paper =
      scenario_to_toml(analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance));
  EXPECT_NE(paper.find("\ndamping_ratio = 0.7\n"), std::string::npos) << paper;
  EXPECT_EQ(paper.find("0.69999999999999996"), std::string::npos);
  EXPECT_NE(paper.find("\nbulk_modulus_Pa = 7e+08\n"), std::string::npos);
  EXPECT_NE(paper.find("\nmass_kg = 100.0\n"), std::string::npos);  // a float, not an integer
}

TEST(ScenarioToml, ExportThenLoadIsExact) {
  for (const sim::Scenario& s : exported_scenarios()) {
    const std::string text = scenario_to_toml(s);
    const sim::Scenario back = parse_scenario(text, s.name + ".toml");
    EXPECT_EQ(scenario_to_toml(back), text) << s.name;
  }
}

TEST(ScenarioToml, EveryKeyHasItsDocAboveAndNonDefaultKeysAreMarked) {
  sim::Scenario s = builtin_scenario("nominal");
  s.plant.load.mass_kg = 120.0;
  const std::vector<std::string> lines = lines_of(scenario_to_toml(s));
  int keys = 0;
  int marked = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (value_of(lines[i]).empty()) continue;
    ++keys;
    ASSERT_GT(i, 0u);
    EXPECT_EQ(lines[i - 1].rfind("# ", 0), 0u) << "no comment above " << lines[i];
    if (lines[i].find("  # default: ") != std::string::npos) ++marked;
  }
  EXPECT_GT(keys, 60);
  // The description (empty by default) and the mass; nothing else differs from the defaults.
  EXPECT_EQ(marked, 2);
  const std::string text = scenario_to_toml(s);
  EXPECT_NE(text.find("\nmass_kg = 120.0  # default: 100.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("#   plant.load.mass_kg = 120.0 (default 100.0)\n"), std::string::npos);
  EXPECT_NE(text.find("\n# [kg] Total moving mass"), std::string::npos);
  // Nothing differs in the default scenario: nothing marked.
  const std::string defaults = scenario_to_toml(sim::Scenario{});
  EXPECT_EQ(defaults.find("# default: "), std::string::npos) << defaults;
  EXPECT_NE(defaults.find("none here"), std::string::npos);
}

TEST(ScenarioToml, DesignPlantKeysAreComparedWithThePlantTheyFallBackTo) {
  // [controller.design_plant] keys a file leaves out take the [plant] values: those are the
  // defaults its marks refer to (paper 4.2.2: true mass 120 kg, the controller's model 100 kg).
  const std::string text = scenario_to_toml(
      analysis::paper_scenario(analysis::PaperExperiment::kUncertainParameters));
  EXPECT_NE(text.find("#   controller.design_plant.load.mass_kg = 100.0 (default 120.0)\n"),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace hydrosteer::io
