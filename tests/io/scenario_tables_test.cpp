// The composite scenario is described once (sim/scenario_tables.hpp), and the loader, the TOML
// export, the JSON summary and the parameter docs all walk that description. This test
// enumerates the description and checks each of the four against every table in it (and the
// two writers against nothing more), so a walker that skips a table or a kind of node fails.
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/parameter_docs.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/io/summary.hpp"
#include "hydrosteer/sim/scenario_tables.hpp"

namespace hydrosteer::io {
namespace {

using sim::tables::NodeKind;
using sim::tables::Presence;

struct TablePath {
  std::string path;     // "plant.fluid"
  Presence presence;    // of its top-level table
  bool optional;        // inside an optional table ([controller.design_plant...])
};

template <class Nodes>
void enumerate(const Nodes& nodes, const std::string& prefix, Presence presence, bool optional,
               std::vector<TablePath>& out) {
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    if (node.name.empty()) return;  // keys shared with the parent table
    const Presence p = prefix.empty() ? node.presence : presence;
    const std::string path = sim::tables::join(prefix, node.name);
    out.push_back({path, p, optional});
    if constexpr (Node::kind == NodeKind::group) enumerate(node.children, path, p, optional, out);
    if constexpr (Node::kind == NodeKind::optional_group) {
      enumerate(node.children, path, p, true, out);
    }
  });
}

std::vector<TablePath> all_tables() {
  std::vector<TablePath> out;
  enumerate(sim::tables::scenario_tables(), "", Presence::always, false, out);
  return out;
}

std::set<std::string> expected_tables(bool open_loop) {
  std::set<std::string> out;
  for (const auto& t : all_tables()) {
    if (sim::tables::belongs(t.presence, open_loop)) out.insert(t.path);
  }
  return out;
}

/// A closed-loop scenario that states a design plant, and an open-loop one.
sim::Scenario closed_loop_with_design_plant() {
  sim::Scenario s;
  model::PlantParameters design = s.plant;
  design.load.mass_kg = 100.0;
  s.design_plant = design;
  return s;
}

sim::Scenario open_loop() { return builtin_scenario("open_loop"); }

void collect_toml_tables(const toml::table& table, const std::string& prefix,
                         std::set<std::string>& out) {
  for (const auto& [key, node] : table) {
    if (const auto* sub = node.as_table()) {
      const std::string path = sim::tables::join(prefix, key.str());
      out.insert(path);
      collect_toml_tables(*sub, path, out);
    }
  }
}

void collect_json_objects(const nlohmann::json& object, const std::string& prefix,
                          std::set<std::string>& out) {
  for (const auto& [key, value] : object.items()) {
    if (value.is_object()) {
      const std::string path = sim::tables::join(prefix, key);
      out.insert(path);
      collect_json_objects(value, path, out);
    }
  }
}

TEST(ScenarioTables, DescribeTheWholeFileFormat) {
  std::set<std::string> paths;
  for (const auto& t : all_tables()) {
    EXPECT_TRUE(paths.insert(t.path).second) << "described twice: " << t.path;
  }
  // Spot checks against the documented format (docs/configuration.md): every kind of node.
  for (const char* path : {"scenario", "plant", "plant.fluid", "plant.valve", "sensors",
                           "sensors.pressure2", "actuator", "simulation", "reference",
                           "disturbance", "controller", "controller.design_plant",
                           "controller.design_plant.load", "open_loop"}) {
    EXPECT_TRUE(paths.count(path)) << path;
  }
  EXPECT_EQ(paths.size(), 21u);
}

TEST(ScenarioTables, TheLoaderReadsEveryTable) {
  // An unknown key in a table is reported at that table's path: the loader walked into it
  // and checked its keys (a skipped table would be ignored or rejected as a whole).
  for (const auto& t : all_tables()) {
    const std::string text = "[" + t.path + "]\nno_such_key = 1\n";
    try {
      (void)parse_scenario(text, "t.toml");
      ADD_FAILURE() << t.path << ": an unknown key was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), t.path + ".no_such_key") << e.what();
      EXPECT_EQ(e.where().line, 2u) << e.what();
      EXPECT_NE(std::string(e.what()).find("unknown"), std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioTables, TheTomlExportWritesEveryTableAndNoOther) {
  for (const sim::Scenario& s : {closed_loop_with_design_plant(), open_loop()}) {
    const std::string text = scenario_to_toml(s);
    const toml::table root = toml::parse(text);
    std::set<std::string> written;
    collect_toml_tables(root, "", written);
    EXPECT_EQ(written, expected_tables(s.open_loop)) << text;
  }
  // Absent, the optional table is not written (the file says what the scenario says).
  std::set<std::string> written;
  collect_toml_tables(toml::parse(scenario_to_toml(sim::Scenario{})), "", written);
  EXPECT_FALSE(written.count("controller.design_plant"));
  EXPECT_TRUE(written.count("controller"));
}

TEST(ScenarioTables, TheSummaryWritesEveryTableAndNoOther) {
  // The summary states what the run used: the design plant even when the file does not.
  for (const sim::Scenario& s : {sim::Scenario{}, closed_loop_with_design_plant(), open_loop()}) {
    const auto settings = nlohmann::json::parse(settings_json(s));
    std::set<std::string> written;
    collect_json_objects(settings, "", written);
    EXPECT_EQ(written, expected_tables(s.open_loop)) << settings.dump(1);
  }
}

TEST(ScenarioTables, TheParameterDocsNameEveryTable) {
  const std::string markdown = parameter_markdown();
  const std::string text = parameter_text();
  for (const auto& t : all_tables()) {
    // "[plant" is the prefix of "[plant.fluid]": a group's sub-tables document it.
    const std::string name = "[" + t.path;
    const bool in_markdown = markdown.find(name + "]") != std::string::npos ||
                             markdown.find(name + ".") != std::string::npos;
    EXPECT_TRUE(in_markdown) << t.path;
    const bool in_text = text.find(name + "]") != std::string::npos ||
                         text.find(name + ".") != std::string::npos;
    EXPECT_TRUE(in_text) << t.path;
  }
}

}  // namespace
}  // namespace hydrosteer::io
