#pragma once
/// \file
/// The composite scenario described once: which tables a scenario file has, where each one's
/// values live in `Scenario`, and the rules between them (a variant selected by `kind`/`type`,
/// tables sharing one TOML table, an optional table, closed- or open-loop only). The io layer's
/// loader, TOML export, JSON summary and parameter docs all walk `scenario_tables()`; each leaf
/// is a struct with its own `Describe<>` table (keys, units, bounds, docs; defaults are S{}).
///
/// Nodes (all names are TOML keys in the parent table; "" is the parent table itself, whose
/// keys the node then shares with its siblings):
///   Fields        the keys of a described struct;
///   Choice        a std::variant of described structs, the alternative named by `selector`;
///   Group         a table of sub-tables (and shared keys);
///   OptionalGroup a group present only when a file states it (std::optional); `effective`
///                 is what the run uses when it is absent, and the loader starts from it.
/// Accessors are generic lambdas `(auto& owner) -> auto&`, so one description serves both the
/// loader (mutable) and the writers (const).

#include <string>
#include <string_view>
#include <tuple>

#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::sim::tables {

/// Which runs a top-level table belongs to.
enum class Presence { always, closed_loop, open_loop };

enum class NodeKind { fields, choice, group, optional_group };

template <class Get>
struct Fields {
  static constexpr NodeKind kind = NodeKind::fields;
  std::string_view name;
  Get get;
  Presence presence;
};

template <class Get>
struct Choice {
  static constexpr NodeKind kind = NodeKind::choice;
  std::string_view name;
  std::string_view selector;  ///< "kind" or "type"
  Get get;
  Presence presence;
  std::string_view doc;  ///< what the table is for (documented with its alternatives)
};

template <class Get, class Children>
struct Group {
  static constexpr NodeKind kind = NodeKind::group;
  std::string_view name;
  Get get;
  Children children;  ///< a std::tuple of nodes, accessors relative to get(owner)
  Presence presence;
};

template <class Get, class Effective, class Children>
struct OptionalGroup {
  static constexpr NodeKind kind = NodeKind::optional_group;
  std::string_view name;
  Get get;              ///< (owner) -> std::optional<T>&
  Effective effective;  ///< (const owner) -> const T&: the value the run uses
  Children children;
  std::string_view doc;  ///< what absence and presence mean
  Presence presence;
};

template <class Get>
constexpr Fields<Get> fields(std::string_view name, Get get,
                             Presence presence = Presence::always) {
  return {name, get, presence};
}

template <class Get>
constexpr Choice<Get> choice(std::string_view name, std::string_view selector, Get get,
                             Presence presence = Presence::always, std::string_view doc = {}) {
  return {name, selector, get, presence, doc};
}

template <class Get, class Children>
constexpr Group<Get, Children> group(std::string_view name, Get get, Children children,
                                     Presence presence = Presence::always) {
  return {name, get, children, presence};
}

template <class Get, class Effective, class Children>
constexpr OptionalGroup<Get, Effective, Children> optional_group(std::string_view name, Get get,
                                                                 Effective effective,
                                                                 Children children,
                                                                 std::string_view doc) {
  return {name, get, effective, children, doc, Presence::always};
}

/// Calls f(node) for every node of a tuple of nodes, in order.
template <class Nodes, class F>
constexpr void for_each_node(const Nodes& nodes, F&& f) {
  std::apply([&](const auto&... node) { (f(node), ...); }, nodes);
}

/// `[prefix.name]`'s dotted path ("" joins nothing).
[[nodiscard]] inline std::string join(std::string_view prefix, std::string_view name) {
  if (name.empty()) return std::string(prefix);
  if (prefix.empty()) return std::string(name);
  return std::string(prefix) + "." + std::string(name);
}

/// Whether a top-level table of `presence` belongs to a run that is (or is not) open loop.
[[nodiscard]] constexpr bool belongs(Presence presence, bool open_loop) noexcept {
  return presence == Presence::always || (presence == Presence::open_loop) == open_loop;
}

/// The sub-tables of a plant description ([plant] and [controller.design_plant]).
constexpr auto plant_tables() {
  return std::tuple{
      fields("fluid", [](auto& p) -> auto& { return p.fluid; }),
      fields("cylinder", [](auto& p) -> auto& { return p.cylinder; }),
      fields("load", [](auto& p) -> auto& { return p.load; }),
      fields("valve", [](auto& p) -> auto& { return p.valve; }),
  };
}

inline constexpr std::string_view kDesignPlantDoc =
    "The plant the controller is designed on (its nominal model), with the same sub-tables and "
    "keys as `[plant]`. Absent: the controller is designed on the true plant `[plant]`. "
    "Present: a full plant description whose omitted keys take the `[plant]` values, so a file "
    "states only what the controller believes differently (the paper's 4.2.2: `mass_kg = "
    "100.0` while the true slider weighs 120 kg). Not allowed with `[open_loop]`.";

inline constexpr std::string_view kOpenLoopDoc =
    "Instead of `[controller]` (never with it): an open-loop voltage profile into the valve, "
    "for system identification. Each position value of the profile is read as a voltage in V "
    "(a sine with `amplitude_m = 1.0` is a 1 V sine).";

/// Every table of a scenario file, in the order docs/configuration.md presents them. The
/// runtime's tables ([runtime], [supervisor], [faults.NAME]) belong to rt's RuntimeConfig and
/// are described there.
constexpr auto scenario_tables() {
  const auto self = [](auto& s) -> auto& { return s; };
  return std::tuple{
      fields("scenario", self),
      group("plant", [](auto& s) -> auto& { return s.plant; }, plant_tables()),
      group("sensors", [](auto& s) -> auto& { return s.sensors; },
            std::tuple{fields("", self),
                       fields("position", [](auto& n) -> auto& { return n.position; }),
                       fields("pressure1", [](auto& n) -> auto& { return n.pressure1; }),
                       fields("pressure2", [](auto& n) -> auto& { return n.pressure2; })}),
      fields("actuator", [](auto& s) -> auto& { return s.actuator; }),
      fields("simulation", [](auto& s) -> auto& { return s.simulation; }),
      choice("reference", "kind", [](auto& s) -> auto& { return s.reference; }),
      group("disturbance", [](auto& s) -> auto& { return s.disturbance; },
            std::tuple{fields("", self),
                       choice("", "kind", [](auto& d) -> auto& { return d.profile; })}),
      group("controller", self,
            std::tuple{choice("", "type", [](auto& s) -> auto& { return s.controller; }),
                       optional_group(
                           "design_plant", [](auto& s) -> auto& { return s.design_plant; },
                           [](const auto& s) -> const auto& { return sim::design_plant(s); },
                           plant_tables(), kDesignPlantDoc)},
            Presence::closed_loop),
      choice("open_loop", "kind", [](auto& s) -> auto& { return s.open_loop_input.voltage; },
             Presence::open_loop, kOpenLoopDoc),
  };
}

}  // namespace hydrosteer::sim::tables
