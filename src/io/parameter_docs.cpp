#include "hydrosteer/io/parameter_docs.hpp"

#include <cmath>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/scenario_tables.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io {

namespace {

struct Row {
  std::string key, unit, default_value, admissible, doc;
};

struct Section {
  std::string title;  // "[plant.fluid]" or "[reference] kind = \"sine\""
  std::vector<Row> rows;
  std::string note;   // a table without keys of its own says what it holds instead
};

std::string number(double value) {
  if (std::isinf(value)) return value > 0 ? "inf (omit the key)" : "-inf (omit the key)";
  return fmt::format("{:g}", value);
}

template <class S>
Section describe(std::string title, const S& defaults) {
  Section section{std::move(title), {}, {}};
  const auto add = [&](const auto& row) {
    using R = std::decay_t<decltype(row)>;
    const auto& value = defaults.*(row.member);
    Row out{std::string(row.key), "", "", "", std::string(row.doc)};
    if constexpr (requires { row.names; }) {
      out.unit = "-";
      out.default_value = fmt::format("\"{}\"", row.names[static_cast<std::size_t>(value)]);
      out.admissible = "one of: " + detail::join(std::span<const std::string_view>(row.names));
    } else if constexpr (std::is_same_v<R, BoolFieldInfo<S>>) {
      out.unit = "-";
      out.default_value = value ? "true" : "false";
      out.admissible = "true, false";
    } else if constexpr (std::is_same_v<R, StringFieldInfo<S>>) {
      out.unit = "text";
      out.default_value = fmt::format("\"{}\"", value);
      out.admissible = row.must_be_non_empty ? "non-empty" : "any";
    } else if constexpr (std::is_same_v<R, FieldInfo<S>>) {
      out.unit = std::string(row.unit);
      out.default_value = number(value);
      out.admissible = row.bounds.describe();
    } else {  // integer rows
      out.unit = std::string(row.unit);
      out.default_value = fmt::format("{}", value);
      out.admissible = fmt::format("integer in [{}, {}]", row.lower, row.upper);
    }
    section.rows.push_back(std::move(out));
  };
  for_each_field<S>(add);
  return section;
}

template <class Variant>
void describe_alternatives(std::vector<Section>& out, std::string_view table,
                           std::string_view selector) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (out.push_back(describe(
         fmt::format("[{}] {} = \"{}\"", table, selector,
                     variant_name<std::variant_alternative_t<I, Variant>>()),
         std::variant_alternative_t<I, Variant>{})),
     ...);
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
}

/// One address per type: tells whether a variant's alternatives are documented already.
template <class T>
constexpr char kTypeTag = 0;

struct DocWalk {
  std::vector<Section> sections;
  std::vector<std::pair<const void*, std::string>> documented_variants;  // type tag, table
};

/// The sections of `nodes` (a walk of sim::tables::scenario_tables()), defaults from `defaults`.
template <class Owner, class Nodes>
void describe_nodes(DocWalk& walk, const Owner& defaults, const Nodes& nodes,
                    const std::string& prefix) {
  using sim::tables::NodeKind;
  std::string shared_selector;  // a variant sharing this table selects with it
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    if constexpr (std::decay_t<decltype(node)>::kind == NodeKind::choice) {
      if (node.name.empty()) shared_selector = node.selector;
    }
  });
  sim::tables::for_each_node(nodes, [&](const auto& node) {
    using Node = std::decay_t<decltype(node)>;
    const std::string path = sim::tables::join(prefix, node.name);
    if constexpr (Node::kind == NodeKind::fields) {
      std::string title = fmt::format("[{}]", path);
      if (node.name.empty() && !shared_selector.empty()) {
        title += fmt::format(" (any {})", shared_selector);
      }
      walk.sections.push_back(describe(std::move(title), node.get(defaults)));
    } else if constexpr (Node::kind == NodeKind::choice) {
      using Variant = std::decay_t<decltype(node.get(defaults))>;
      const void* tag = &kTypeTag<Variant>;
      for (const auto& [seen, where] : walk.documented_variants) {
        if (seen != tag) continue;
        walk.sections.push_back(
            Section{fmt::format("[{}]", path), {},
                    fmt::format("{} Its `{}` alternatives and their keys are those of `[{}]`.",
                                node.doc, node.selector, where)});
        return;
      }
      if (!node.doc.empty()) {
        walk.sections.push_back(Section{fmt::format("[{}]", path), {}, std::string(node.doc)});
      }
      describe_alternatives<Variant>(walk.sections, path, node.selector);
      walk.documented_variants.emplace_back(tag, path);
    } else if constexpr (Node::kind == NodeKind::group) {
      describe_nodes(walk, node.get(defaults), node.children, path);
    } else {
      // Not expanded: the same tables as the group it defaults to; listed by name.
      std::vector<std::string> tables;
      sim::tables::for_each_node(node.children, [&](const auto& child) {
        tables.push_back(fmt::format("`[{}]`", sim::tables::join(path, child.name)));
      });
      walk.sections.push_back(Section{
          fmt::format("[{}]", path), {},
          fmt::format("{} Its tables: {}.", node.doc, fmt::join(tables, ", "))});
    }
  });
}

std::vector<Section> all_sections() {
  const sim::Scenario defaults;
  DocWalk walk;
  describe_nodes(walk, defaults, sim::tables::scenario_tables(), "");
  // [identify]: read by identify and identify validate only (identify_table.cpp).
  const sim::IdentifySpec identify;
  walk.sections.push_back(describe("[identify]", identify));
  walk.sections.push_back(describe("[identify.columns]", identify.columns));
  walk.sections.push_back(describe("[identify.units]", identify.units));
  std::vector<std::string> free;
  for (const auto& p : sim::kIdentifiableParameters) {
    free.push_back(fmt::format("`{}` ({}: {:g} to {:g}{})", p.key, p.what, p.lower, p.upper,
                               p.relative ? " times the rig file's value" : ""));
  }
  walk.sections.push_back(Section{
      "[identify.free]", {},
      fmt::format("The parameters to estimate, one `KEY = [LO, HI]` each (the search interval "
                  "in the key's unit; the rig file's value is where the fit starts), or `KEY = "
                  "[]` for the default interval. KEY is a numeric scenario key or `{}` (the "
                  "sensors' common delay, in control periods). Default intervals: {}; any other "
                  "numeric key needs its bounds.",
                  sim::kLatencyKey, fmt::join(free, ", "))});
  return std::move(walk.sections);
}

std::string escape_cell(std::string text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}

}  // namespace

std::string parameter_markdown() {
  std::string text;
  for (const auto& section : all_sections()) {
    text += fmt::format("#### `{}`\n\n", section.title);
    if (!section.note.empty()) {
      text += section.note + "\n\n";
      continue;
    }
    if (section.rows.empty()) {
      text += "No parameters.\n\n";
      continue;
    }
    text += "| key | unit | default | admissible | meaning and source |\n";
    text += "|---|---|---|---|---|\n";
    for (const auto& r : section.rows) {
      text += fmt::format("| `{}` | {} | {} | {} | {} |\n", r.key, escape_cell(r.unit),
                          escape_cell(r.default_value), escape_cell(r.admissible),
                          escape_cell(r.doc));
    }
    text += "\n";
  }
  return text;
}

std::string parameter_text() {
  std::string text;
  for (const auto& section : all_sections()) {
    text += section.title + "\n";
    if (!section.note.empty()) text += "  " + section.note + "\n";
    for (const auto& r : section.rows) {
      text += fmt::format("  {} = {}  [{}]  admissible: {}\n      {}\n", r.key, r.default_value,
                          r.unit, r.admissible, r.doc);
    }
    text += "\n";
  }
  return text;
}

}  // namespace hydrosteer::io
