#include "hydrosteer/sim/scenario_fields.hpp"

#include <stdexcept>
#include <type_traits>
#include <utility>
#include <variant>

#include <fmt/format.h>

#include "hydrosteer/model/key_suggestion.hpp"
#include "hydrosteer/sim/scenario_tables.hpp"

namespace hydrosteer::sim {

namespace {

using tables::NodeKind;

/// What the walk found: the numeric keys (resolvable) and the other keys, with why not.
struct KeyIndex {
  std::vector<ScenarioField> numeric;
  std::vector<std::pair<std::string, std::string_view>> other;  ///< key, its kind of value
};

/// `Path` is a callable Scenario& -> Owner&: where the rows' struct lives in a scenario.
template <class S, class Path>
void add_rows(KeyIndex& index, const std::string& prefix, const Path& path) {
  for_each_field<S>([&](const auto& row) {
    using Row = std::decay_t<decltype(row)>;
    std::string key = tables::join(prefix, row.key);
    if constexpr (std::is_same_v<Row, FieldInfo<S>>) {
      const auto member = row.member;
      index.numeric.push_back(
          {std::move(key), std::string(row.unit), row.bounds,
           [path, member](Scenario& s) -> double& { return path(s).*member; }});
    } else if constexpr (requires { row.lower; }) {
      index.other.emplace_back(std::move(key), "an integer key (a count or a seed)");
    } else if constexpr (requires { row.names; }) {
      index.other.emplace_back(std::move(key), "a choice");
    } else if constexpr (std::is_same_v<Row, BoolFieldInfo<S>>) {
      index.other.emplace_back(std::move(key), "a boolean");
    } else {
      index.other.emplace_back(std::move(key), "a text key");
    }
  });
}

template <class Owner, class Path, class Nodes>
void walk_nodes(KeyIndex& index, const Owner& owner, const Path& path, const Nodes& nodes,
                const std::string& prefix);

template <class Owner, class Path, class Node>
void walk_node(KeyIndex& index, const Owner& owner, const Path& path, const Node& node,
               const std::string& prefix) {
  const std::string here = tables::join(prefix, node.name);
  const auto get = node.get;
  if constexpr (Node::kind == NodeKind::fields) {
    using S = std::decay_t<decltype(node.get(owner))>;
    add_rows<S>(index, here, [path, get](Scenario& s) -> S& { return get(path(s)); });
  } else if constexpr (Node::kind == NodeKind::choice) {
    // Only the selected alternative: its keys are the ones this scenario's file can state.
    const auto& variant = node.get(owner);
    std::visit(
        [&](const auto& alternative) {
          using Alt = std::decay_t<decltype(alternative)>;
          add_rows<Alt>(index, here, [path, get](Scenario& s) -> Alt& {
            return std::get<Alt>(get(path(s)));
          });
        },
        variant);
  } else if constexpr (Node::kind == NodeKind::group) {
    using Child = std::decay_t<decltype(node.get(owner))>;
    walk_nodes(index, node.get(owner),
               [path, get](Scenario& s) -> Child& { return get(path(s)); }, node.children,
               here);
  } else {
    // An optional table only when the scenario states it (the design plant).
    const auto& stated = node.get(owner);
    if (!stated.has_value()) return;
    using Child = std::decay_t<decltype(*stated)>;
    walk_nodes(index, *stated, [path, get](Scenario& s) -> Child& { return *get(path(s)); },
               node.children, here);
  }
}

template <class Owner, class Path, class Nodes>
void walk_nodes(KeyIndex& index, const Owner& owner, const Path& path, const Nodes& nodes,
                const std::string& prefix) {
  tables::for_each_node(nodes,
                        [&](const auto& node) { walk_node(index, owner, path, node, prefix); });
}

KeyIndex index_of(const Scenario& scenario) {
  KeyIndex index;
  const auto root = [](Scenario& s) -> Scenario& { return s; };
  tables::for_each_node(tables::scenario_tables(), [&](const auto& node) {
    if (!tables::belongs(node.presence, scenario.open_loop)) return;
    walk_node(index, scenario, root, node, "");
  });
  return index;
}

}  // namespace

ScenarioField find_scenario_field(const Scenario& scenario, std::string_view dotted_key) {
  KeyIndex index = index_of(scenario);
  for (auto& field : index.numeric) {
    if (field.key == dotted_key) return std::move(field);
  }
  for (const auto& [key, what] : index.other) {
    if (key == dotted_key) {
      throw std::invalid_argument(fmt::format(
          "'{}' is {}, not a real-valued parameter: campaigns sample real parameters only",
          dotted_key, what));
    }
  }
  std::vector<std::string_view> valid;
  valid.reserve(index.numeric.size());
  for (const auto& field : index.numeric) valid.push_back(field.key);
  std::string message = fmt::format("'{}' is not a numeric key of this scenario", dotted_key);
  if (const auto near = closest_key(dotted_key, valid); !near.empty()) {
    message += fmt::format("; did you mean '{}'?", near);
  }
  message += fmt::format(
      " (a key of a kind/type alternative resolves only when the base scenario selects it, "
      "[controller.design_plant] keys only when it states that table) valid: {}",
      fmt::join(valid, ", "));
  throw std::invalid_argument(message);
}

std::vector<std::string> scenario_field_keys(const Scenario& scenario) {
  std::vector<std::string> keys;
  for (auto& field : index_of(scenario).numeric) keys.push_back(std::move(field.key));
  return keys;
}

}  // namespace hydrosteer::sim
