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

#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/model/parameter_table.hpp"
#include "load_context.hpp"

namespace hydrosteer::io::detail {

using hydrosteer::for_each_field;  // model/parameter_table.hpp

inline std::string join_path(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : std::string(prefix) + "." + std::string(key);
}

// --- one value ---------------------------------------------------------------------------------

/// Reads `node` into the member of `row` (field_reader.hpp: the rules every format shares).
template <class Row, class S>
void read_row(const Row& row, const toml::node& node, S& out, const LoadContext& ctx,
              const std::string& path) {
  if (const std::string error = assign(row, input_value(node), out); !error.empty()) {
    ctx.fail(ctx.position(node), path, error);
  }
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
    for_each_field<S>([&](const auto& row) {
      if (found || row.key != key.str()) return;
      found = true;
      ctx.remember(path, ctx.position(key));
      read_row(row, node, out, ctx, path);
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
                           join(variant_names<Variant>()), type_name(*node)));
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
    ctx.fail(ctx.locate(selector_path), selector_path,
             unknown_name_message(name, variant_names<Variant>(),
                                  "a known " + std::string(selector)));
  }
}

}  // namespace hydrosteer::io::detail
