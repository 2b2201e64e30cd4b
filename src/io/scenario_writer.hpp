#pragma once
// Private to the io layer: writes a scenario's values as a tree of tables by walking
// sim::tables::scenario_tables(), the one description of the composite. The TOML export
// (scenario_toml.cpp) and the JSON summary (summary.cpp) differ only in their Emitter:
//   using Table = ...;                                 a table of the output format
//   static Table table();                              an empty one
//   template <class S> static Table fields(const S&);  the Describe<S> keys of one struct
//   template <class V> static Table choice(const V&, std::string_view selector);
//   static void merge(Table& into, Table&& from);      keys shared with the parent table
//   static void put(Table& into, std::string_view name, Table&& sub);
//   static constexpr bool kEffectiveOptionals;         true: an OptionalGroup is always
//                                                      written with the value the run uses;
//                                                      false: only when the scenario states it

#include <string_view>
#include <utility>

#include "hydrosteer/sim/scenario_tables.hpp"

namespace hydrosteer::io::detail {

template <class E, class Owner, class Nodes>
void write_nodes(typename E::Table& out, const Owner& owner, const Nodes& nodes);

template <class E, class Owner, class Node>
void write_node(typename E::Table& out, const Owner& owner, const Node& node) {
  using sim::tables::NodeKind;
  const auto place = [&](typename E::Table&& table) {
    if (node.name.empty()) {
      E::merge(out, std::move(table));
    } else {
      E::put(out, node.name, std::move(table));
    }
  };
  if constexpr (Node::kind == NodeKind::fields) {
    place(E::fields(node.get(owner)));
  } else if constexpr (Node::kind == NodeKind::choice) {
    place(E::choice(node.get(owner), node.selector));
  } else if constexpr (Node::kind == NodeKind::group) {
    typename E::Table table = E::table();
    write_nodes<E>(table, node.get(owner), node.children);
    place(std::move(table));
  } else {
    const auto& stated = node.get(owner);
    if (!E::kEffectiveOptionals && !stated.has_value()) return;
    typename E::Table table = E::table();
    write_nodes<E>(table, E::kEffectiveOptionals ? node.effective(owner) : *stated,
                   node.children);
    place(std::move(table));
  }
}

template <class E, class Owner, class Nodes>
void write_nodes(typename E::Table& out, const Owner& owner, const Nodes& nodes) {
  sim::tables::for_each_node(nodes, [&](const auto& node) { write_node<E>(out, owner, node); });
}

/// Every table of `scenario` that belongs to its run (closed or open loop).
template <class E>
[[nodiscard]] typename E::Table write_scenario(const sim::Scenario& scenario) {
  typename E::Table root = E::table();
  sim::tables::for_each_node(sim::tables::scenario_tables(), [&](const auto& node) {
    if (!sim::tables::belongs(node.presence, scenario.open_loop)) return;
    write_node<E>(root, scenario, node);
  });
  return root;
}

}  // namespace hydrosteer::io::detail
