#include "hydrosteer/io/scenario_toml.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/sim/scenario.hpp"
#include "runtime_tables.hpp"
#include "scenario_writer.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

/// Comments are wrapped to this width (the project's line length).
constexpr std::size_t kCommentColumns = 99;

/// The shortest text that reads back to the same double (std::to_chars without a format),
/// spelled as a TOML float: "0.7", "1e-14", "4000.0" (a bare "4000" would be an integer).
std::string toml_float(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  std::string out(text, end);
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";  // "n": inf, nan
  return out;
}

std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

/// One `key = value` line, the comment above it, and the value a file without it gets.
struct Key {
  std::string name;
  std::string value;
  std::string doc;
  std::string fallback;  ///< same spelling as `value`
};

struct NamedTextTable;

/// A TOML table as text: its keys in the order of the Describe<> tables, then its sub-tables.
/// (A named struct, not std::pair<std::string, TextTable>: a pair of an incomplete type is
/// ill-formed, and clang rejects it.)
struct TextTable {
  std::vector<Key> keys;
  std::vector<NamedTextTable> tables;
};

struct NamedTextTable {
  std::string name;
  TextTable table;
};

template <class Row>
std::string doc_of(const Row& row) {
  if constexpr (requires { row.unit; }) {
    return fmt::format("[{}] {}", row.unit, row.doc);
  } else {
    return std::string(row.doc);
  }
}

template <class S>
TextTable to_table(const S& object, const S& defaults) {
  TextTable out;
  const auto put = [&](const auto& row) {
    using R = std::decay_t<decltype(row)>;
    const auto& value = object.*(row.member);
    const auto& fallback = defaults.*(row.member);
    const auto add = [&](std::string text, std::string fallback_text) {
      out.keys.push_back({std::string(row.key), std::move(text), doc_of(row),
                          std::move(fallback_text)});
    };
    if constexpr (requires { row.names; }) {
      add(toml_string(row.names[static_cast<std::size_t>(value)]),
          toml_string(row.names[static_cast<std::size_t>(fallback)]));
    } else if constexpr (std::is_same_v<R, FieldInfo<S>>) {
      // An infinite value is left out: that is how a file says "never ends" (docs).
      if (std::isfinite(value)) add(toml_float(value), toml_float(fallback));
    } else if constexpr (std::is_same_v<R, BoolFieldInfo<S>>) {
      add(value ? "true" : "false", fallback ? "true" : "false");
    } else if constexpr (std::is_same_v<R, StringFieldInfo<S>>) {
      add(toml_string(value), toml_string(fallback));
    } else {  // integer rows (seeds are below 2^63 by their bounds)
      add(fmt::format("{}", value), fmt::format("{}", fallback));
    }
  };
  for_each_field<S>(put);
  return out;
}

template <class Variant>
TextTable variant_table(const Variant& variant, const Variant& defaults,
                        std::string_view selector) {
  return std::visit(
      [&](const auto& alt) {
        using Alt = std::decay_t<decltype(alt)>;
        // The loader keeps the alternative a file does not name, and starts its keys from
        // the defaults of that alternative.
        const Alt* same = std::get_if<Alt>(&defaults);
        TextTable fields = to_table(alt, same != nullptr ? *same : Alt{});
        TextTable out;
        out.keys.push_back(
            {std::string(selector), toml_string(variant_name<Alt>()),
             fmt::format("one of: {}", fmt::join(variant_names<Variant>(), ", ")),
             toml_string(std::visit(
                 [](const auto& d) { return variant_name<std::decay_t<decltype(d)>>(); },
                 defaults))});
        for (auto& key : fields.keys) out.keys.push_back(std::move(key));
        return out;
      },
      variant);
}

struct TomlEmitter {
  using Table = TextTable;
  static constexpr bool kEffectiveOptionals = false;  // the file states what the scenario states
  static Table table() { return {}; }
  template <class S>
  static Table fields(const S& object, const S& defaults) {
    return to_table(object, defaults);
  }
  template <class V>
  static Table choice(const V& variant, const V& defaults, std::string_view selector) {
    return variant_table(variant, defaults, selector);
  }
  static void merge(Table& into, Table&& from) {
    for (auto& key : from.keys) into.keys.push_back(std::move(key));
    for (auto& table : from.tables) into.tables.push_back(std::move(table));
  }
  static void put(Table& into, std::string_view name, Table&& sub) {
    into.tables.push_back(NamedTextTable{std::string(name), std::move(sub)});
  }
};

/// `text` as comment lines of at most kCommentColumns characters (words are not split).
void comment(std::string& out, std::string_view text) {
  std::string line = "#";
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t space = text.find(' ', at);
    if (space == std::string_view::npos) space = text.size();
    const std::string_view word = text.substr(at, space - at);
    at = space + 1;
    if (word.empty()) continue;
    if (line.size() > 1 && line.size() + 1 + word.size() > kCommentColumns) {
      out += line + '\n';
      line = "#";
    }
    line += ' ';
    line += word;
  }
  if (line.size() > 1) out += line + '\n';
}

/// Long texts (descriptions) shortened for the summary at the top; the key itself has it all.
std::string abbreviated(const std::string& value) {
  constexpr std::size_t kLongest = 40;
  return value.size() <= kLongest ? value : value.substr(0, kLongest - 4) + "...\"";
}

void collect_changed(const TextTable& table, const std::string& path,
                     std::vector<std::string>& out) {
  for (const auto& key : table.keys) {
    if (key.value != key.fallback) {
      out.push_back(fmt::format("{} = {} (default {})", sim::tables::join(path, key.name),
                                abbreviated(key.value), abbreviated(key.fallback)));
    }
  }
  for (const auto& [name, sub] : table.tables) {
    collect_changed(sub, sim::tables::join(path, name), out);
  }
}

void render(std::string& out, const TextTable& table, const std::string& path) {
  if (!path.empty() && (!table.keys.empty() || table.tables.empty())) {
    out += fmt::format("\n[{}]\n", path);
  }
  for (const auto& key : table.keys) {
    comment(out, key.doc);
    out += fmt::format("{} = {}", key.name, key.value);
    if (key.value != key.fallback) out += fmt::format("  # default: {}", key.fallback);
    out += '\n';
  }
  for (const auto& [name, sub] : table.tables) render(out, sub, sim::tables::join(path, name));
}

/// [identify] with its sub-tables; [identify.free] as `KEY = [LO, HI]` lines (a bare dotted
/// key, which TOML reads back as nested tables: identify_table.cpp joins them again).
TextTable identify_table(const sim::IdentifySpec& spec) {
  const sim::IdentifySpec defaults;
  TextTable out = to_table(spec, defaults);
  out.tables.push_back({"columns", to_table(spec.columns, defaults.columns)});
  out.tables.push_back({"units", to_table(spec.units, defaults.units)});
  TextTable free;
  for (const auto& p : spec.free) {
    const std::string value =
        p.has_bounds() ? fmt::format("[{}, {}]", toml_float(p.lower), toml_float(p.upper)) : "[]";
    const auto* known = sim::identifiable_parameter(p.key);
    std::string doc = known != nullptr ? std::string(known->what) : "a scenario key";
    doc += p.has_bounds() ? ": estimated within [LO, HI], in the key's unit"
                          : ": estimated within its default interval";
    free.keys.push_back({p.key, value, doc, "(not free)"});
  }
  out.tables.push_back({"free", std::move(free)});
  return out;
}

}  // namespace

toml::table detail::scenario_to_table(const sim::Scenario& s) {
  // The export reads back exactly (the round-trip tests).
  return toml::parse(std::string_view(scenario_to_toml(s)), std::string_view("built-in scenario"));
}

std::string scenario_to_toml(const sim::Scenario& s) {
  TextTable root = detail::write_scenario<TomlEmitter>(s);
  if (s.identify) root.tables.push_back({"identify", identify_table(*s.identify)});
  std::vector<std::string> changed;
  collect_changed(root, "", changed);
  std::string out;
  comment(out, fmt::format(
                   "Scenario \"{}\", every key written out (hydrosteer's scenario_to_toml). "
                   "Above each key: its unit and meaning. A key that differs from its default "
                   "(what a file that leaves it out gets) ends in a comment `default: X`; {}:",
                   s.name, changed.empty() ? "none here" : fmt::format("{} here", changed.size())));
  for (const auto& line : changed) out += fmt::format("#   {}\n", line);
  render(out, root, "");
  return out;
}

}  // namespace hydrosteer::io
