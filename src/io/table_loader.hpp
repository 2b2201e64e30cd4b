#pragma once
// Private to the io layer: loads any struct S that has a Describe<S> table from a TOML table,
// and any std::variant of such structs selected by a `kind`/`type` key. Unknown keys, wrong
// types and out-of-bounds values are errors that name file:line:column, the key, and what
// would be valid. No per-struct code: a new parameter struct needs only its Describe<>.

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "hydrosteer/io/sim_describe.hpp"
#include "hydrosteer/model/parameter_table.hpp"
#include "load_context.hpp"

namespace hydrosteer::io::detail {

using hydrosteer::for_each_row;    // model/parameter_table.hpp
using hydrosteer::for_each_table;

/// Every key S accepts, in table order.
template <class S>
[[nodiscard]] std::vector<std::string_view> keys_of() {
  std::vector<std::string_view> keys;
  for_each_table<S>([&](const auto& rows) {
    for_each_row(rows, [&](const auto& row) { keys.push_back(row.key); });
  });
  return keys;
}

inline std::string join_path(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : std::string(prefix) + "." + std::string(key);
}

// --- one value of each row kind ----------------------------------------------------------------

template <class S>
void read_row(const FieldInfo<S>& row, const toml::node& node, S& out, const LoadContext& ctx,
              const std::string& path) {
  double value = 0.0;
  if (const auto* f = node.as_floating_point()) {
    value = f->get();
  } else if (const auto* i = node.as_integer()) {
    value = static_cast<double>(i->get());
  } else {
    ctx.fail(ctx.position(node), path,
             fmt::format("expected a number in {}, got {}", row.unit, type_name(node)));
  }
  if (!std::isfinite(value) || !row.bounds.contains(value)) {
    ctx.fail(ctx.position(node), path,
             fmt::format("{:g} is out of range: must be a finite value in {} {}", value,
                         row.bounds.describe(), row.unit));
  }
  out.*(row.member) = value;
}

template <class S, class Int>
void read_row(const IntFieldInfo<S, Int>& row, const toml::node& node, S& out,
              const LoadContext& ctx, const std::string& path) {
  const auto* i = node.as_integer();
  if (i == nullptr) {
    ctx.fail(ctx.position(node), path,
             fmt::format("expected an integer ({}), got {}", row.unit, type_name(node)));
  }
  const std::int64_t value = i->get();
  if (std::cmp_less(value, row.lower) || std::cmp_greater(value, row.upper)) {
    ctx.fail(ctx.position(node), path,
             fmt::format("{} is out of range: must be an integer in [{}, {}]", value, row.lower,
                         row.upper));
  }
  out.*(row.member) = static_cast<Int>(value);
}

template <class S, class Enum, std::size_t N>
void read_row(const ChoiceFieldInfo<S, Enum, N>& row, const toml::node& node, S& out,
              const LoadContext& ctx, const std::string& path) {
  const std::span<const std::string_view> names(row.names);
  const auto* s = node.as_string();
  if (s == nullptr) {
    ctx.fail(ctx.position(node), path,
             fmt::format("expected a string, one of: {}; got {}", join(names), type_name(node)));
  }
  for (std::size_t k = 0; k < N; ++k) {
    if (row.names[k] == s->get()) {
      out.*(row.member) = static_cast<Enum>(k);
      return;
    }
  }
  std::string message = "'" + s->get() + "' is not a valid choice";
  if (const auto near = closest(s->get(), names); !near.empty()) {
    message += "; did you mean '" + std::string(near) + "'?";
  }
  ctx.fail(ctx.position(node), path, message + " valid: " + join(names));
}

template <class S>
void read_row(const BoolFieldInfo<S>& row, const toml::node& node, S& out,
              const LoadContext& ctx, const std::string& path) {
  const auto* b = node.as_boolean();
  if (b == nullptr) {
    ctx.fail(ctx.position(node), path,
             fmt::format("expected a boolean (true or false), got {}", type_name(node)));
  }
  out.*(row.member) = b->get();
}

template <class S>
void read_row(const StringFieldInfo<S>& row, const toml::node& node, S& out,
              const LoadContext& ctx, const std::string& path) {
  const auto* s = node.as_string();
  if (s == nullptr) {
    ctx.fail(ctx.position(node), path, fmt::format("expected a string, got {}", type_name(node)));
  }
  if (row.must_be_non_empty && s->get().empty()) {
    ctx.fail(ctx.position(node), path, "must not be empty");
  }
  out.*(row.member) = s->get();
}

// --- whole tables --------------------------------------------------------------------------------

/// Loads the keys of `table` into `out` (keys not given keep their current value).
/// Keys in `extra_keys` are left to the caller; any other unknown key is an error unless
/// `reject_unknown` is false.
template <class S>
void load_table(const toml::table& table, S& out, LoadContext& ctx, std::string_view prefix,
                const std::vector<std::string_view>& extra_keys = {},
                bool reject_unknown = true) {
  for (const auto& entry : table) {
    const auto& key = entry.first;  // not a structured binding: clang 14 cannot capture one
    const auto& node = entry.second;
    const std::string path = join_path(prefix, key.str());
    bool found = false;
    for_each_table<S>([&](const auto& rows) {
      for_each_row(rows, [&](const auto& row) {
        if (found || row.key != key.str()) return;
        found = true;
        ctx.remember(path, ctx.position(key));
        read_row(row, node, out, ctx, path);
      });
    });
    if (found) continue;
    bool extra = false;
    for (const auto k : extra_keys) extra = extra || k == key.str();
    if (extra || !reject_unknown) continue;
    std::vector<std::string_view> valid = keys_of<S>();
    valid.insert(valid.end(), extra_keys.begin(), extra_keys.end());
    ctx.fail(ctx.position(key), path, unknown_key_message(key.str(), valid));
  }
}

/// Names of all alternatives of a variant, in order.
template <class Variant>
[[nodiscard]] std::vector<std::string_view> alternative_names() {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<std::string_view>{
        variant_name<std::variant_alternative_t<I, Variant>>()...};
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
}

/// Loads a variant of described structs: `selector` ("kind" or "type") names the alternative
/// (if absent the current alternative is kept), the other keys are that alternative's fields,
/// starting from its defaults.
template <class Variant>
void load_variant(const toml::table& table, Variant& out, LoadContext& ctx,
                  std::string_view prefix, std::string_view selector,
                  const std::vector<std::string_view>& extra_keys = {}) {
  std::string name(std::visit([](const auto& alt) {
    return variant_name<std::decay_t<decltype(alt)>>();
  }, out));
  const std::string selector_path = join_path(prefix, selector);
  if (const toml::node* node = table.get(selector)) {
    const auto* s = node->as_string();
    if (s == nullptr) {
      ctx.fail(ctx.position(*node), selector_path,
               fmt::format("expected a string, one of: {}; got {}",
                           join(alternative_names<Variant>()), type_name(*node)));
    }
    name = s->get();
    ctx.remember(selector_path, ctx.position(*node));
  }
  std::vector<std::string_view> extra = extra_keys;
  extra.push_back(selector);
  bool matched = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    const auto try_one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
      using Alt = std::variant_alternative_t<K, Variant>;
      if (matched || variant_name<Alt>() != name) return;
      matched = true;
      Alt value{};
      load_table(table, value, ctx, prefix, extra);
      out = std::move(value);
    };
    (try_one(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
  if (!matched) {
    const auto names = alternative_names<Variant>();
    std::string message = "'" + name + "' is not a known " + std::string(selector);
    if (const auto near = closest(name, names); !near.empty()) {
      message += "; did you mean '" + std::string(near) + "'?";
    }
    ctx.fail(ctx.locate(selector_path), selector_path, message + " valid: " + join(names));
  }
}

}  // namespace hydrosteer::io::detail
