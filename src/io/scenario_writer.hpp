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
// An emitter may also take the values a key falls back to when a file leaves it out (the TOML
// export marks the keys that differ from them):
//   template <class S> static Table fields(const S&, const S& defaults);
//   template <class V> static Table choice(const V&, const V& defaults, std::string_view);
// The defaults walk alongside: sim::Scenario{} at the root, an OptionalGroup's `effective`
// value of an owner without it (what the loader starts from when a file states the table).

#include <string_view>
#include <utility>

#include "hydrosteer/sim/scenario_tables.hpp"

namespace hydrosteer::io::detail {

template <class E, class Owner, class Nodes>
void write_nodes(typename E::Table& out, const Owner& owner, const Owner& defaults,
                 const Nodes& nodes);

template <class E, class Owner, class Node>
void write_node(typename E::Table& out, const Owner& owner, const Owner& defaults,
                const Node& node) {
  using sim::tables::NodeKind;
  const auto place = [&](typename E::Table&& table) {
    if (node.name.empty()) {
      E::merge(out, std::move(table));
    } else {
      E::put(out, node.name, std::move(table));
    }
  };
  if constexpr (Node::kind == NodeKind::fields) {
    if constexpr (requires { E::fields(node.get(owner), node.get(defaults)); }) {
      place(E::fields(node.get(owner), node.get(defaults)));
    } else {
      place(E::fields(node.get(owner)));
    }
  } else if constexpr (Node::kind == NodeKind::choice) {
    if constexpr (requires { E::choice(node.get(owner), node.get(defaults), node.selector); }) {
      place(E::choice(node.get(owner), node.get(defaults), node.selector));
    } else {
      place(E::choice(node.get(owner), node.selector));
    }
  } else if constexpr (Node::kind == NodeKind::group) {
    typename E::Table table = E::table();
    write_nodes<E>(table, node.get(owner), node.get(defaults), node.children);
    place(std::move(table));
  } else {
    const auto& stated = node.get(owner);
    if (!E::kEffectiveOptionals && !stated.has_value()) return;
    typename E::Table table = E::table();
    const auto& value = E::kEffectiveOptionals ? node.effective(owner) : *stated;
    Owner without = owner;  // what the loader starts from when a file states the table
    node.get(without).reset();
    const auto fallback = node.effective(without);
    write_nodes<E>(table, value, fallback, node.children);
    place(std::move(table));
  }
}

template <class E, class Owner, class Nodes>
void write_nodes(typename E::Table& out, const Owner& owner, const Owner& defaults,
                 const Nodes& nodes) {
  sim::tables::for_each_node(
      nodes, [&](const auto& node) { write_node<E>(out, owner, defaults, node); });
}

/// Every table of `scenario` that belongs to its run (closed or open loop).
template <class E>
[[nodiscard]] typename E::Table write_scenario(const sim::Scenario& scenario) {
  typename E::Table root = E::table();
  const sim::Scenario defaults{};
  sim::tables::for_each_node(sim::tables::scenario_tables(), [&](const auto& node) {
    if (!sim::tables::belongs(node.presence, scenario.open_loop)) return;
    write_node<E>(root, scenario, defaults, node);
  });
  return root;
}

}  // namespace hydrosteer::io::detail
