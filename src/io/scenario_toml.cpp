#include "hydrosteer/io/scenario_toml.hpp"

#include <cmath>
#include <sstream>

#include "hydrosteer/sim/scenario.hpp"
#include "scenario_writer.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

template <class S>
toml::table to_table(const S& object) {
  toml::table out;
  const auto put = [&](const auto& row) {
    using R = std::decay_t<decltype(row)>;
    const auto& value = object.*(row.member);
    const std::string key(row.key);
    if constexpr (requires { row.names; }) {
      out.insert_or_assign(key, std::string(row.names[static_cast<std::size_t>(value)]));
    } else if constexpr (std::is_same_v<R, FieldInfo<S>>) {
      if (std::isfinite(value)) out.insert_or_assign(key, value);
    } else if constexpr (std::is_same_v<R, BoolFieldInfo<S>> ||
                         std::is_same_v<R, StringFieldInfo<S>>) {
      out.insert_or_assign(key, value);
    } else {  // integer rows (seeds are below 2^63 by their bounds)
      out.insert_or_assign(key, static_cast<std::int64_t>(value));
    }
  };
  detail::for_each_table<S>([&](const auto& rows) { detail::for_each_row(rows, put); });
  return out;
}

template <class Variant>
toml::table variant_table(const Variant& variant, std::string_view selector) {
  return std::visit(
      [&](const auto& alt) {
        toml::table out = to_table(alt);
        out.insert_or_assign(std::string(selector),
                             std::string(variant_name<std::decay_t<decltype(alt)>>()));
        return out;
      },
      variant);
}

struct TomlEmitter {
  using Table = toml::table;
  static constexpr bool kEffectiveOptionals = false;  // the file states what the scenario states
  static Table table() { return {}; }
  template <class S>
  static Table fields(const S& object) {
    return to_table(object);
  }
  template <class V>
  static Table choice(const V& variant, std::string_view selector) {
    return variant_table(variant, selector);
  }
  static void merge(Table& into, Table&& from) {
    for (auto&& [key, node] : from) into.insert_or_assign(key, std::move(node));
  }
  static void put(Table& into, std::string_view name, Table&& sub) {
    into.insert_or_assign(std::string(name), std::move(sub));
  }
};

}  // namespace

std::string scenario_to_toml(const sim::Scenario& s) {
  std::ostringstream text;
  text << detail::write_scenario<TomlEmitter>(s) << "\n";
  return text.str();
}

}  // namespace hydrosteer::io
